# SPDX-License-Identifier: Apache-2.0
# vsa_bench_model: Google Benchmark of the spring models (host_tools/vsa bench model).
if(VSA_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  find_package(CLI11 CONFIG REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  add_executable(vsa_bench_model bench_model.cpp)
  target_link_libraries(vsa_bench_model PRIVATE vsa::spring vsa::spring_table_data vsa::elastica
                                                benchmark::benchmark CLI11::CLI11 nlohmann_json::nlohmann_json
                                                vsa::warnings)
endif()
