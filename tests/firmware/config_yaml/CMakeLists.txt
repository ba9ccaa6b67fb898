# SPDX-License-Identifier: Apache-2.0
vsa_add_gtest(config_file_test SOURCES config_file_test.cpp LIBS vsa::config_yaml)
