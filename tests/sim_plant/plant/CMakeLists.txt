# SPDX-License-Identifier: Apache-2.0
vsa_add_gtest(small_deflection_spring_test SOURCES small_deflection_spring_test.cpp LIBS vsa::plant)
vsa_add_gtest(tabulated_spring_test SOURCES tabulated_spring_test.cpp LIBS vsa::plant)
vsa_add_gtest(torque_drive_test SOURCES torque_drive_test.cpp LIBS vsa::plant)
vsa_add_gtest(environment_test SOURCES environment_test.cpp LIBS vsa::plant)
vsa_add_gtest(sensor_model_test SOURCES sensor_model_test.cpp LIBS vsa::plant)
vsa_add_gtest(plant_test SOURCES plant_test.cpp LIBS vsa::plant)
vsa_add_gtest(plant_spring_factory_test SOURCES plant_spring_factory_test.cpp LIBS vsa::plant)
vsa_add_gtest(plant_config_file_test SOURCES plant_config_file_test.cpp LIBS vsa::plant_config)
vsa_add_gtest(plant_faults_test SOURCES plant_faults_test.cpp LIBS vsa::plant)
vsa_add_gtest(spring_truth_test SOURCES spring_truth_test.cpp LIBS vsa::plant_config vsa::elastica)
vsa_add_gtest(spring_error_test SOURCES spring_error_test.cpp
              LIBS vsa::spring_error_report vsa::spring_table_builder vsa::spring_table_data vsa::elastica)
