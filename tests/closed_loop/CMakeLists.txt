# SPDX-License-Identifier: Apache-2.0
# The closed-loop tier (label closed_loop): the real controller against the real plant, one process.
foreach(unit step_response latency_grid stiffness_change stiffness_hold wall_torque motor2_energy motor2_hold safety roller_servo_compare homing)
  vsa_add_gtest(${unit}_test SOURCES ${unit}_test.cpp LABEL closed_loop
                LIBS vsa::control vsa::spring_table_data vsa::plant vsa::plant_hal_link vsa::config_yaml)
endforeach()
# The perturbed plant (config/sim_plant_perturbed.yaml) with an identified table built in-process.
vsa_add_gtest(perturbed_spring_test SOURCES perturbed_spring_test.cpp LABEL closed_loop
              LIBS vsa::control vsa::spring_table_data vsa::spring_table_builder vsa::plant vsa::plant_config
                   vsa::plant_hal_link vsa::config_yaml)

if(VSA_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
