# SPDX-License-Identifier: Apache-2.0
# vsa_bench_control: the control core's cycle time, and (a counter) the full-range stiffness
# change time measured against the simulated plant. It lives with the closed-loop tier because it
# needs the plant: firmware/ never links sim_plant/.
find_package(benchmark REQUIRED)
add_executable(vsa_bench_control bench_control.cpp)
target_link_libraries(vsa_bench_control PRIVATE vsa::control vsa::spring_table_data vsa::plant vsa::plant_hal_link
                                                benchmark::benchmark vsa::warnings)

