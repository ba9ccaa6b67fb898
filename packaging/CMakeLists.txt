# SPDX-License-Identifier: Apache-2.0
# The vsa-firmware Debian package (CPack DEB), from this tree: arm64 from the board-aarch64 tree,
# amd64 from host-release. host_tools/vsa package [--arch arm64|amd64] builds the firmware and the
# package info, then runs cpack; the .deb lands in <tree>/packages/.
#
#   /usr/bin/vsa_firmware                        the firmware (liblcm linked in statically: VSA_LCM_STATIC)
#   /usr/bin/vsa_drives                          check | apply | backup | restore of the drive settings (over CAN)
#   /etc/vsa/odrive_endpoints_emulated_0.6.10.json  the emulated drives' endpoint file (conffile; real drives: the
#                                                vendor's flat_endpoints.json, named in can_bus.yaml drive_endpoints)
#   /etc/vsa/actuator.yaml, /etc/vsa/can_bus.yaml   conffiles: config/default_actuator.yaml, can_bus.yaml
#   (/etc/vsa/spring_table.bin                   not in the package: the table file vsa flash --config ships with
#                                                its config; the unit runs it when it exists)
#   /etc/default/vsa-firmware                    conffile: the firmware's options (VSA_FIRMWARE_ARGS), CAN bit rate
#   /lib/systemd/system/vsa-firmware.service     the unit (systemd/)
#   /usr/lib/vsa-firmware/vsa-can-setup          the unit's ExecStartPre: the CAN interface up at its bit rate
#   /usr/share/doc/vsa-firmware/README.Debian, BUILD (the version and git commit it was built from)
# Only the vsa-firmware install component goes into the package.
set(_component vsa-firmware)
set(_config "${PROJECT_SOURCE_DIR}/config")

install(TARGETS vsa_firmware vsa_drives RUNTIME DESTINATION bin COMPONENT ${_component})
install(FILES "${_config}/default_actuator.yaml" DESTINATION /etc/vsa RENAME actuator.yaml COMPONENT ${_component})
install(FILES "${_config}/can_bus.yaml" "${_config}/odrive_endpoints_emulated_0.6.10.json" DESTINATION /etc/vsa
        COMPONENT ${_component})
install(FILES default/vsa-firmware DESTINATION /etc/default COMPONENT ${_component})
install(FILES systemd/vsa-firmware.service DESTINATION /lib/systemd/system COMPONENT ${_component})
install(PROGRAMS vsa-can-setup DESTINATION lib/vsa-firmware COMPONENT ${_component})
install(FILES README.Debian "${VSA_BUILD_INFO_DIR}/BUILD" DESTINATION share/doc/vsa-firmware
        COMPONENT ${_component})

# The version: BUILD and package_info.cmake come from cmake/VsaBuildInfo.cmake (the target
# vsa_build_info, in every build), the same run that gives the firmware its identity.

# Debian architecture of this tree.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set(_arch arm64)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(_arch amd64)
else()
  set(_arch "${CMAKE_SYSTEM_PROCESSOR}")
endif()

# Run-time dependencies. Natively, dpkg-shlibdeps finds them from the binary's NEEDED libraries
# and the host's dpkg database. A cross build's target libraries are in the board's sysroot,
# which dpkg does not know: there the dependencies come from this table (soname -> package, the
# versions dpkg-shlibdeps gives the amd64 build on Debian 12), and the package's pre-build check
# (check_staged.cmake) refuses a NEEDED library the table lacks; a test holds the table's packages
# to those dpkg-shlibdeps finds for the native (amd64) package.
set(VSA_DEB_SONAME_PACKAGES
  "libyaml-cpp.so.0.7=libyaml-cpp0.7 (>= 0.7.0)"
  "libcrypto.so.3=libssl3 (>= 3.0.0)"
  "libglib-2.0.so.0=libglib2.0-0 (>= 2.31.8)"
  "libsystemd.so.0=libsystemd0"
  "libstdc++.so.6=libstdc++6 (>= 11)"
  "libgcc_s.so.1=libgcc-s1 (>= 3.0)"
  "libm.so.6=libc6 (>= 2.34)"
  "libc.so.6=libc6 (>= 2.34)")
set(_depends "adduser, iproute2")  # postinst's adduser; vsa-can-setup's ip
if(CMAKE_CROSSCOMPILING)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS OFF)
  set(_seen "")
  foreach(_entry IN LISTS VSA_DEB_SONAME_PACKAGES)
    string(REGEX MATCH "=(.*)$" _dep "${_entry}")  # the first '=' (REGEX REPLACE would eat '>=' too)
    set(_dep "${CMAKE_MATCH_1}")
    if(NOT _dep IN_LIST _seen)
      list(APPEND _seen "${_dep}")
      string(APPEND _depends ", ${_dep}")
    endif()
  endforeach()
else()
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
endif()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME vsa-firmware)
set(CPACK_DEBIAN_PACKAGE_NAME vsa-firmware)
set(CPACK_PACKAGE_VENDOR "VSA controller project")
set(CPACK_PACKAGE_CONTACT "VSA controller maintainers <maintainers@vsa-controller.invalid>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "firmware of the leaf-spring variable stiffness actuator, as a systemd service")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "vsa_firmware runs the actuator's fixed-rate control loop against its ODrive drives on CAN
(or a simulated plant over LCM), as the real-time service vsa-firmware.service: a dedicated
user, SCHED_FIFO and locked memory, the systemd watchdog fed from the loop's health.")
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE "${_arch}")
set(CPACK_DEBIAN_PACKAGE_DEPENDS "${_depends}")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
  "${CMAKE_CURRENT_SOURCE_DIR}/debian/conffiles" "${CMAKE_CURRENT_SOURCE_DIR}/debian/postinst"
  "${CMAKE_CURRENT_SOURCE_DIR}/debian/prerm" "${CMAKE_CURRENT_SOURCE_DIR}/debian/postrm")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)
set(CPACK_STRIP_FILES TRUE)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_PACKAGE_DIRECTORY "${CMAKE_BINARY_DIR}/packages")
set(CPACK_INSTALL_CMAKE_PROJECTS "${CMAKE_BINARY_DIR};${PROJECT_NAME};${_component};/")
set(CPACK_PROJECT_CONFIG_FILE "${CMAKE_CURRENT_SOURCE_DIR}/cpack_project_config.cmake")
set(CPACK_PRE_BUILD_SCRIPTS "${CMAKE_CURRENT_SOURCE_DIR}/check_staged.cmake")
# For those two scripts, which run inside cpack:
set(CPACK_VSA_PACKAGE_INFO "${VSA_BUILD_INFO_DIR}/package_info.cmake")
set(CPACK_VSA_SONAME_PACKAGES "${VSA_DEB_SONAME_PACKAGES}")
set(CPACK_VSA_CROSS "${CMAKE_CROSSCOMPILING}")
set(CPACK_VSA_READELF "${CMAKE_READELF}")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")  # replaced by package_info.cmake's at cpack time
include(CPack)
