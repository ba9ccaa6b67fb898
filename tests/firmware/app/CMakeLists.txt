# SPDX-License-Identifier: Apache-2.0
add_subdirectory(lcm)
vsa_add_gtest(app_command_auth_test SOURCES command_auth_test.cpp LIBS vsa::app)
vsa_add_gtest(app_control_loop_refusals_test SOURCES control_loop_refusals_test.cpp ../../hal/sim/alloc_counter.cpp
              LIBS vsa::app vsa::config_yaml vsa::spring_table_data)
target_include_directories(app_control_loop_refusals_test PRIVATE ../../hal/sim)
vsa_add_gtest(app_lcm_links_test SOURCES lcm_links_test.cpp LIBS vsa::app)
vsa_add_gtest(app_service_notify_test SOURCES service_notify_test.cpp LIBS vsa::app)
vsa_add_gtest(app_identity_source_test SOURCES identity_source_test.cpp LIBS vsa::app)
vsa_add_gtest(app_calibration_file_test SOURCES calibration_file_test.cpp LIBS vsa::app)
vsa_add_gtest(app_spring_table_file_test SOURCES spring_table_file_test.cpp
              LIBS vsa::spring_table_file vsa::spring_table_data vsa::spring_table_builder vsa::config_yaml)
