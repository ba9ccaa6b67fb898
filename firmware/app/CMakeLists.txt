# SPDX-License-Identifier: Apache-2.0
# The firmware application on the board's Linux (the composition root):
#   vsa::app_lcm  the operator link over LCM: telemetry/event structs, channels, translators (lcm/)
#   vsa::app      the fixed-rate loop, the LCM helper threads (signed commands: command_auth), the
#                 HAL backend registry
#   vsa_firmware  the program
# The HAL backends are linked privately, for the registry alone (--hal sim|can).
include(VsaLcm)
include(VsaBuildInfo)
find_package(Threads REQUIRED)
add_subdirectory(lcm)
find_package(CLI11 CONFIG REQUIRED)
# HMAC-SHA256 of signed commands (libcrypto; Debian libssl-dev).
find_package(OpenSSL REQUIRED)

add_library(vsa_app
  src/app_options.cpp
  src/command_auth.cpp
  src/control_loop.cpp
  src/hal_registry.cpp
  src/identity_source.cpp
  src/lcm_links.cpp
  src/realtime.cpp)
add_library(vsa::app ALIAS vsa_app)
target_include_directories(vsa_app PUBLIC include)
# vsa/app/build_info.h (version, commit, build type, target), regenerated when git's HEAD moves.
vsa_build_info(vsa_app)
target_link_libraries(vsa_app PUBLIC vsa::control vsa::hal_interface vsa::app_lcm vsa::rt Threads::Threads
                              PRIVATE vsa::hal_sim vsa::cli OpenSSL::Crypto vsa::warnings)
# The socketcan backend joins the registry when its folder is in the tree (hal/ is configured
# after firmware/, so test for the folder, not the target).
if(EXISTS "${PROJECT_SOURCE_DIR}/hal/socketcan/CMakeLists.txt")
  target_link_libraries(vsa_app PRIVATE vsa::hal_socketcan)
  target_compile_definitions(vsa_app PRIVATE VSA_APP_HAVE_SOCKETCAN=1)
endif()

add_executable(vsa_firmware src/main.cpp)
target_link_libraries(vsa_firmware PRIVATE vsa::app vsa::config_yaml vsa::spring vsa::spring_table_data
                                           vsa::warnings)
