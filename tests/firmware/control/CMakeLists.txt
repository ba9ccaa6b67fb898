# SPDX-License-Identifier: Apache-2.0
# The control core's unit tests (label unit): one binary per unit.
foreach(unit gain_schedule setpoint_shaper energy_meter feedback_monitor deflection_limit
             link_load_observer motor1_loop roller_servo roller_target controller_command controller_mode
             controller_faults controller_submit_table command_limits controller_homing plausibility_monitor
             stiffness_estimate)
  vsa_add_gtest(${unit}_test SOURCES ${unit}_test.cpp LIBS vsa::control)
endforeach()
# Overrides the global operator new/delete: its own binary.
vsa_add_gtest(controller_alloc_test SOURCES controller_alloc_test.cpp LIBS vsa::control)
# The control section of config/default_actuator.yaml against ControlConfig's defaults.
vsa_add_gtest(control_config_test SOURCES control_config_test.cpp LIBS vsa::control vsa::config_yaml)
