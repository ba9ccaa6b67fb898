# SPDX-License-Identifier: Apache-2.0
add_subdirectory(plant)
add_subdirectory(spring)
add_subdirectory(hal_link)
add_subdirectory(can_drives)
add_subdirectory(lcm_server)
