# SPDX-License-Identifier: Apache-2.0
# The plant's LCM front end:
#   vsa::plant_server  lockstep / real-time stepping of vsa::plant over LCM (in-process API)
#   vsa_sim_plant      the program
include(VsaLcm)
find_package(CLI11 CONFIG REQUIRED)

add_library(vsa_plant_server src/plant_server.cpp src/plant_state_lcm.cpp src/server_args.cpp)
add_library(vsa::plant_server ALIAS vsa_plant_server)
target_include_directories(vsa_plant_server PUBLIC include)
# It speaks the sim HAL's wire (vsa::sim_wire), translating the plant's ports (vsa::plant_hal_link).
target_link_libraries(vsa_plant_server PUBLIC vsa::plant vsa::sim_wire vsa::plant_hal_link vsa::rt PRIVATE vsa::cli vsa::warnings)

add_executable(vsa_sim_plant src/main.cpp)
target_link_libraries(vsa_sim_plant PRIVATE vsa::plant_server vsa::plant_config vsa::config_yaml vsa::warnings)
