# SPDX-License-Identifier: Apache-2.0
# vsa::control: the portable control core (no OS, no heap after construction, no exceptions).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
add_library(vsa_control
  src/command_limits.cpp
  src/controller.cpp
  src/controller_command.cpp
  src/controller_setpoints.cpp
  src/deflection_limit.cpp
  src/energy_meter.cpp
  src/feedback_monitor.cpp
  src/gain_schedule.cpp
  src/homing.cpp
  src/link_load_observer.cpp
  src/motor1_loop.cpp
  src/plausibility_monitor.cpp
  src/names.cpp
  src/roller_servo.cpp
  src/roller_target.cpp
  src/setpoint_shaper.cpp)
add_library(vsa::control ALIAS vsa_control)
target_include_directories(vsa_control PUBLIC include)
target_link_libraries(vsa_control PUBLIC vsa::config vsa::spring Eigen3::Eigen
                                  PRIVATE vsa::core_flags vsa::warnings)
