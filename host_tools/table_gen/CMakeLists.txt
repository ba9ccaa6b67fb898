# SPDX-License-Identifier: Apache-2.0
# The spring table generator: vsa::spring_table_builder tabulates the elastica (tests use it to
# build tables at run time); vsa_table_gen writes the firmware's table from a config file: as C++
# source (firmware/spring/table_data runs it at build time) or as a table file (--table-out) for
# vsa_firmware --spring-table.
add_library(vsa_spring_table_builder src/spring_table_builder.cpp src/spring_table_source.cpp)
add_library(vsa::spring_table_builder ALIAS vsa_spring_table_builder)
target_include_directories(vsa_spring_table_builder PUBLIC include)
target_link_libraries(vsa_spring_table_builder PUBLIC vsa::spring PRIVATE vsa::elastica vsa::warnings)

find_package(CLI11 CONFIG REQUIRED)
add_executable(vsa_table_gen src/main.cpp)
target_link_libraries(vsa_table_gen PRIVATE vsa::spring_table_builder vsa::spring_table_file vsa::config_yaml
                                            CLI11::CLI11 vsa::warnings)
target_link_libraries(vsa_table_gen PRIVATE vsa::elastica)  # --eval: the elastica at given points

# vsa_spring_error: a spring table (the nominal one, or a table file as the firmware loads it: an
# identified one among them) against the plant's spring truth (host_tools/vsa spring error). Here,
# not in sim_plant: it loads table files with the firmware's loader (vsa::spring_table_file).
find_package(nlohmann_json 3 REQUIRED)
add_executable(vsa_spring_error src/spring_error_main.cpp)
target_link_libraries(vsa_spring_error PRIVATE vsa::spring_error_report vsa::plant_config vsa::spring_table_builder
                                               vsa::spring_table_data vsa::spring_table_file vsa::config_yaml
                                               CLI11::CLI11 nlohmann_json::nlohmann_json vsa::warnings)
