# SPDX-License-Identifier: Apache-2.0
vsa_add_gtest(small_spring_model_test SOURCES small_spring_model_test.cpp LIBS vsa::spring)
vsa_add_gtest(root_find_test SOURCES root_find_test.cpp LIBS vsa::spring)
vsa_add_gtest(inverse_stiffness_test SOURCES inverse_stiffness_test.cpp LIBS vsa::spring)
vsa_add_gtest(spring_table_test SOURCES spring_table_test.cpp
              LIBS vsa::spring vsa::spring_table_data vsa::spring_table_builder vsa::elastica
                   vsa::config_yaml)
vsa_add_gtest(spring_table_check_test SOURCES spring_table_check_test.cpp
              LIBS vsa::spring vsa::spring_table_data vsa::config_yaml)
vsa_add_gtest(spring_no_alloc_test SOURCES spring_no_alloc_test.cpp
              LIBS vsa::spring vsa::spring_table_data)
