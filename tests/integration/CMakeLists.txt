# SPDX-License-Identifier: Apache-2.0
# Integration tier (ctest -L integration): the firmware and the plant across LCM.
#   lcm_loop_test        in one process over memq:// (the real loop, HAL, plant server and controller)
#   lcm_<scenario>       vsa_firmware and vsa_sim_plant as processes over udpm, each scenario in a
#                        private network namespace of its own (lcm_scenarios.py)
#   lcm_identity_<s>     the identity message, two named actuators on one network (lcm_identity.py)
vsa_add_gtest(lcm_loop_test SOURCES lcm_loop_test.cpp ../hal/sim/alloc_counter.cpp
              LIBS vsa::app vsa::hal_sim vsa::plant_server vsa::plant_config vsa::config_yaml vsa::spring_table_data
              LABEL integration)
target_include_directories(lcm_loop_test PRIVATE ../hal/sim)

# The scenarios need the venv's Python (lcm) and root for unshare -n.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  foreach(scenario step_deterministic plant_killed watchdog bad_commands cli_refusals realtime_shutdown
                   signed_probe)
    add_test(NAME lcm_${scenario}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/lcm_scenarios.py --scenario ${scenario})
    set_tests_properties(lcm_${scenario} PROPERTIES
      LABELS integration
      TIMEOUT 120
      SKIP_RETURN_CODE 77
      ENVIRONMENT
        "VSA_ROOT=${PROJECT_SOURCE_DIR};VSA_BUILD=${PROJECT_BINARY_DIR};PYTHONPATH=${PROJECT_SOURCE_DIR}/host_tools")
  endforeach()
  # The identity message and two named actuators on one LCM network (lcm_identity.py).
  foreach(scenario identity two_named named_session)
    add_test(NAME lcm_identity_${scenario}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/lcm_identity.py --scenario ${scenario})
    set_tests_properties(lcm_identity_${scenario} PROPERTIES
      LABELS integration
      TIMEOUT 120
      SKIP_RETURN_CODE 77
      ENVIRONMENT
        "VSA_ROOT=${PROJECT_SOURCE_DIR};VSA_BUILD=${PROJECT_BINARY_DIR};PYTHONPATH=${PROJECT_SOURCE_DIR}/host_tools:${CMAKE_CURRENT_SOURCE_DIR}")
  endforeach()
endif()

# The spring table as data: a config with other leaves runs with its table file (--spring-table)
# in lockstep against the plant; damaged, short or foreign table files are refused.
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME spring_table_file
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/spring_table_file.sh $<TARGET_FILE:vsa_table_gen>
                   $<TARGET_FILE:vsa_sim_plant> $<TARGET_FILE:vsa_firmware>
                   ${PROJECT_SOURCE_DIR}/config/default_actuator.yaml ${PROJECT_SOURCE_DIR}/config/sim_plant.yaml 2000)
  set_tests_properties(spring_table_file PROPERTIES LABELS integration TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()

# Cross builds (preset board-aarch64): the board's firmware through the emulator against the host's
# plant (VSA_HOST_PLANT, a host-built vsa_sim_plant) over udpm in a private network namespace. The
# lcm_* scenarios above start the build's programs directly, which an aarch64 build cannot do here.
set(VSA_HOST_PLANT "" CACHE FILEPATH "Cross builds: a host-built vsa_sim_plant for the cross integration test")
if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR AND EXISTS "${VSA_HOST_PLANT}")
  add_test(NAME cross_lockstep
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cross_lockstep.sh "${VSA_HOST_PLANT}"
                   ${PROJECT_SOURCE_DIR}/config/default_actuator.yaml
                   ${PROJECT_SOURCE_DIR}/config/sim_plant.yaml 2000
                   -- ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:vsa_firmware>)
  set_tests_properties(cross_lockstep PROPERTIES LABELS integration TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()

if(VSA_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
