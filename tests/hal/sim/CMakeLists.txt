# SPDX-License-Identifier: Apache-2.0
vsa_add_gtest(plant_wire_test SOURCES plant_wire_test.cpp LIBS vsa::sim_wire)
vsa_add_gtest(sim_hal_test SOURCES sim_hal_test.cpp alloc_counter.cpp LIBS vsa::hal_sim)
