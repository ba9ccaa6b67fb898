# SPDX-License-Identifier: Apache-2.0
# The firmware application on the board's Linux (the composition root):
#   vsa::app_lcm  the operator link over LCM: telemetry/event structs, channels, translators (lcm/)
#   vsa::app      the fixed-rate loop, the LCM helper threads (signed commands: command_auth), the
#                 HAL backend registry
#   vsa_firmware  the program
# The HAL backends are linked privately, for the registry alone (--hal sim|can).
include(VsaLcm)
find_package(Threads REQUIRED)
add_subdirectory(lcm)
find_package(CLI11 CONFIG REQUIRED)
# HMAC-SHA256 of signed commands (libcrypto; Debian libssl-dev).
find_package(OpenSSL REQUIRED)

# vsa::spring_table_file: the spring table as a file (written by vsa_table_gen, loaded by
# vsa_firmware --spring-table), its checksum from libcrypto. Apart from vsa::app so that the host's
# table generator links the same reader and writer without the application.
add_library(vsa_spring_table_file src/spring_table_file.cpp)
add_library(vsa::spring_table_file ALIAS vsa_spring_table_file)
target_include_directories(vsa_spring_table_file PUBLIC include)
target_link_libraries(vsa_spring_table_file PUBLIC vsa::spring PRIVATE OpenSSL::Crypto vsa::warnings)

add_library(vsa_app
  src/app_options.cpp
  src/calibration_file.cpp
  src/command_auth.cpp
  src/control_loop.cpp
  src/hal_registry.cpp
  src/identity_source.cpp
  src/lcm_links.cpp
  src/realtime.cpp
  src/service_notify.cpp)
add_library(vsa::app ALIAS vsa_app)
target_include_directories(vsa_app PUBLIC include)
# vsa/app/build_info.h (version, commit, build type, target), regenerated when git's HEAD moves.
vsa_build_info(vsa_app)
target_link_libraries(vsa_app PUBLIC vsa::control vsa::hal_interface vsa::app_lcm vsa::rt Threads::Threads
                              PRIVATE vsa::hal_sim vsa::cli vsa::config_yaml OpenSSL::Crypto vsa::warnings)
# The socketcan backend joins the registry when its folder is in the tree (hal/ is configured
# after firmware/, so test for the folder, not the target).
if(EXISTS "${PROJECT_SOURCE_DIR}/hal/socketcan/CMakeLists.txt")
  target_link_libraries(vsa_app PRIVATE vsa::hal_socketcan)
  target_compile_definitions(vsa_app PRIVATE VSA_APP_HAVE_SOCKETCAN=1)
endif()

# systemd's sd_notify (service_notify: READY, WATCHDOG, STOPPING) where libsystemd is found (Debian
# libsystemd-dev; the board's sysroot has it too); without it the notifier is a no-op. find_library
# rather than pkg-config: it looks in the cross build's sysroot by itself.
option(VSA_SYSTEMD "Use libsystemd's sd_notify when found (the firmware as a Type=notify service)" ON)
if(VSA_SYSTEMD)
  find_path(VSA_SYSTEMD_INCLUDE_DIR systemd/sd-daemon.h)
  find_library(VSA_SYSTEMD_LIBRARY systemd)
endif()
if(VSA_SYSTEMD AND VSA_SYSTEMD_INCLUDE_DIR AND VSA_SYSTEMD_LIBRARY)
  target_include_directories(vsa_app SYSTEM PRIVATE "${VSA_SYSTEMD_INCLUDE_DIR}")
  target_link_libraries(vsa_app PRIVATE "${VSA_SYSTEMD_LIBRARY}")
  target_compile_definitions(vsa_app PRIVATE VSA_HAVE_LIBSYSTEMD=1)
  message(STATUS "vsa_firmware: sd_notify from ${VSA_SYSTEMD_LIBRARY}")
else()
  target_compile_definitions(vsa_app PRIVATE VSA_HAVE_LIBSYSTEMD=0)
  message(STATUS "vsa_firmware: no libsystemd (libsystemd-dev): the service notifier is a no-op")
endif()

add_executable(vsa_firmware src/main.cpp)
target_link_libraries(vsa_firmware PRIVATE vsa::app vsa::config_yaml vsa::spring vsa::spring_table_data
                                           vsa::spring_table_file vsa::warnings)
