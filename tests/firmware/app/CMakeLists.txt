# SPDX-License-Identifier: Apache-2.0
add_subdirectory(lcm)
vsa_add_gtest(app_command_auth_test SOURCES command_auth_test.cpp LIBS vsa::app)
