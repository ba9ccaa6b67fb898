# The second actuator's CAN bus config of the vcan two-actuator test (test_two_actuators_can.py):
# can_bus_closed_loop.yaml with the node ids 4, 5, 6, so that two drive sets share one vcan0.
# Its drives' rates and timeouts are the first's (relaxed for the TCG-emulated VM).
nodes:
  motor1_node_id: 4
  motor2_node_id: 5
  link_node_id: 6
drives:
  heartbeat_rate_hz: 20.0
  encoder_rate_hz: 500.0
  torques_rate_hz: 50.0
  watchdog_timeout_s: 5.0
master:
  heartbeat_timeout_s: 6.0
  bringup_timeout_s: 30.0
  read_timeout_s: 4.0
