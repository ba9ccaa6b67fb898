# SPDX-License-Identifier: Apache-2.0
# Tests mirror the source folders. Tiers are ctest labels:
#   unit        fast, pure logic
#   closed_loop the real control code against the real plant, one process
#   integration across processes and buses (LCM in a private netns, vcan)
#   python      the host tools' pytest suite
#   package     the Debian package's unit (systemd-analyze verify)
include(VsaTest)
add_subdirectory(architecture)
add_subdirectory(firmware)
add_subdirectory(hal)
add_subdirectory(sim_plant)
add_subdirectory(closed_loop)
# The host half of the Cortex-M4F tier: the session generator (the images build with preset mcu-cortex-m4f).
add_subdirectory(mcu)
# The VM runner that gives the vcan tier a CAN-capable kernel where the host has none.
add_test(NAME vm_selftest COMMAND ${PROJECT_SOURCE_DIR}/host_tools/vm/selftest)
set_tests_properties(vm_selftest PROPERTIES LABELS vcan TIMEOUT 600)
add_subdirectory(integration)
add_subdirectory(vcan)
add_subdirectory(scenarios)
add_subdirectory(deploy)
add_subdirectory(packaging)
