# SPDX-License-Identifier: Apache-2.0
# The `sim` HAL backend (Linux only): the control core's ports over LCM to the plant simulator.
#   vsa::sim_wire  the plant link's channels and translators (the sim HAL and the plant's LCM front
#                  end both speak it, as both ends of a CAN bus speak one codec)
#   vsa::hal_sim   the backend: vsa::Hal over LCM to vsa_sim_plant, with its own I/O thread
include(VsaLcm)
find_package(Threads REQUIRED)

add_library(vsa_sim_wire src/plant_wire.cpp)
add_library(vsa::sim_wire ALIAS vsa_sim_wire)
target_include_directories(vsa_sim_wire PUBLIC include)
target_link_libraries(vsa_sim_wire PUBLIC vsa::lcmtypes vsa::control PRIVATE vsa::warnings)

add_library(vsa_hal_sim src/sim_hal.cpp)
add_library(vsa::hal_sim ALIAS vsa_hal_sim)
target_include_directories(vsa_hal_sim PUBLIC include)
target_link_libraries(vsa_hal_sim PUBLIC vsa::sim_wire vsa::hal_interface vsa::rt Threads::Threads PRIVATE vsa::warnings)
