# SPDX-License-Identifier: Apache-2.0
# vsa_model: the spring model CLI (host_tools/vsa model ...).
add_executable(vsa_model main.cpp cli_args.cpp output.cpp)
target_link_libraries(vsa_model PRIVATE vsa::elastica vsa::spring vsa::spring_table_data
                                        vsa::config_yaml vsa::warnings)
