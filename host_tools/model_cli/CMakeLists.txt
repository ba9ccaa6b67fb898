# SPDX-License-Identifier: Apache-2.0
# vsa_model: the spring model CLI (host_tools/vsa model ...).
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_executable(vsa_model main.cpp cli_args.cpp output.cpp)
target_link_libraries(vsa_model PRIVATE vsa::elastica vsa::spring vsa::spring_table_data vsa::control
                                        vsa::config_yaml CLI11::CLI11 nlohmann_json::nlohmann_json
                                        vsa::warnings)
