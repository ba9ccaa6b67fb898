# SPDX-License-Identifier: Apache-2.0
# Benchmarks across processes over LCM (print numbers, never fail on timing); not built by default:
#   cmake --build <build> --target bench_lcm_lockstep     lockstep cycles per second
#   cmake --build <build> --target bench_lcm_telemetry    1 kHz telemetry for 60 s, lost messages counted
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  set(_bench_env VSA_ROOT=${PROJECT_SOURCE_DIR} VSA_BUILD=${PROJECT_BINARY_DIR}
                 PYTHONPATH=${PROJECT_SOURCE_DIR}/host_tools)
  add_custom_target(bench_lcm_lockstep
    COMMAND ${CMAKE_COMMAND} -E env ${_bench_env}
            ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/lcm_bench.py lockstep
    DEPENDS vsa_firmware vsa_sim_plant
    USES_TERMINAL VERBATIM)
  add_custom_target(bench_lcm_telemetry
    COMMAND ${CMAKE_COMMAND} -E env ${_bench_env}
            ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/lcm_bench.py telemetry
    DEPENDS vsa_firmware vsa_sim_plant
    USES_TERMINAL VERBATIM)
endif()
