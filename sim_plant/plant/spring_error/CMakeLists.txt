# SPDX-License-Identifier: Apache-2.0
# vsa::spring_error_report: a spring table against the plant's truth (a SpringModel against a
# PlantSpring over the envelope); vsa_spring_error prints it for the nominal table or a table file
# (host_tools/vsa spring error [--table FILE]).
add_library(vsa_spring_error_report src/spring_error.cpp)
add_library(vsa::spring_error_report ALIAS vsa_spring_error_report)
target_include_directories(vsa_spring_error_report PUBLIC include)
target_link_libraries(vsa_spring_error_report PUBLIC vsa::plant vsa::spring PRIVATE vsa::warnings)

find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_executable(vsa_spring_error main.cpp)
target_link_libraries(vsa_spring_error PRIVATE vsa::spring_error_report vsa::plant_config vsa::spring_table_builder
                                               vsa::spring_table_data vsa::spring_table_file vsa::config_yaml CLI11::CLI11
                                               nlohmann_json::nlohmann_json vsa::warnings)
