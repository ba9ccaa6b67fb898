# SPDX-License-Identifier: Apache-2.0
# Read by cpack (CPACK_PROJECT_CONFIG_FILE): the version the build's vsa_package_info wrote.
if(NOT EXISTS "${CPACK_VSA_PACKAGE_INFO}")
  message(FATAL_ERROR "vsa-firmware: no ${CPACK_VSA_PACKAGE_INFO}: build the target vsa_package_info first "
                      "(host_tools/vsa package does it all)")
endif()
include("${CPACK_VSA_PACKAGE_INFO}")
set(CPACK_PACKAGE_VERSION "${VSA_PACKAGE_VERSION}")
set(CPACK_DEBIAN_PACKAGE_VERSION "${VSA_PACKAGE_VERSION}")
