# SPDX-License-Identifier: Apache-2.0
# The scenario tier: fault scenarios as data (tests/scenarios/*.yaml, vsa_host.scenario), every one
# that applies to the HAL, in lockstep, keyed to the control cycle.
#   scenarios_sim   label integration: vsa_firmware --hal sim against vsa_sim_plant --faults, in a
#                   private network namespace (unshare -n)
#   scenarios_can   label vcan: vsa_firmware --hal can against vsa_can_drives --faults on vcan0, all
#                   in one VM run (host_tools/vm/vcan-run: one boot for every CAN scenario)
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  set(VSA_SCENARIO_OUT ${CMAKE_CURRENT_BINARY_DIR}/out)
  set(VSA_SCENARIO_ENV VSA_ROOT=${PROJECT_SOURCE_DIR} VSA_BUILD=${PROJECT_BINARY_DIR}
                       PYTHONPATH=${PROJECT_SOURCE_DIR}/host_tools PYTHONDONTWRITEBYTECODE=1 VSA_PROGRESS=0)
  add_test(NAME scenarios_sim
           COMMAND ${Python3_EXECUTABLE} -m vsa_host.scenario run all --hal sim --out ${VSA_SCENARIO_OUT})
  set_tests_properties(scenarios_sim PROPERTIES LABELS integration TIMEOUT 600
                                                ENVIRONMENT "${VSA_SCENARIO_ENV}")
  add_test(NAME scenarios_can
           COMMAND ${PROJECT_SOURCE_DIR}/host_tools/vm/vcan-run --timeout 1200 --mem 1024
                   --share-rw ${VSA_SCENARIO_OUT} --
                   sh ${PROJECT_SOURCE_DIR}/tests/vcan/closed_loop/private_can.sh
                   ${Python3_EXECUTABLE} -m vsa_host.scenario run all --hal can --out ${VSA_SCENARIO_OUT})
  set_tests_properties(scenarios_can PROPERTIES LABELS vcan TIMEOUT 1300
                                                ENVIRONMENT "${VSA_SCENARIO_ENV};VSA_SCENARIO_STAGE=vm")
endif()
