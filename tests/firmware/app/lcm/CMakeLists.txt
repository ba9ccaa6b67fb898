# SPDX-License-Identifier: Apache-2.0
vsa_add_gtest(lcm_translate_test SOURCES translate_test.cpp LIBS vsa::app_lcm)
vsa_add_gtest(command_log_test SOURCES command_log_test.cpp LIBS vsa::app_lcm)
vsa_add_gtest(lcm_identity_test SOURCES identity_test.cpp LIBS vsa::app_lcm)
