# SPDX-License-Identifier: Apache-2.0
# vsa::spring_error_report: a spring table against the plant's truth (a SpringModel against a
# PlantSpring over the envelope); vsa_spring_error (host_tools/table_gen) prints it for the nominal
# table or a table file (host_tools/vsa spring error [--table FILE]).
add_library(vsa_spring_error_report src/spring_error.cpp)
add_library(vsa::spring_error_report ALIAS vsa_spring_error_report)
target_include_directories(vsa_spring_error_report PUBLIC include)
target_link_libraries(vsa_spring_error_report PUBLIC vsa::plant vsa::spring PRIVATE vsa::warnings)
