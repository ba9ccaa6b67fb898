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

