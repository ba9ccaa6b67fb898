# A second actuator on the same CAN bus as the first (host_tools/config/can_bus.yaml): the same
# schedule with the node ids 4, 5, 6. Give its actuator config a `name:` of its own (its LCM
# channels are then NAME/VSA_...), set its ODrives' <axis>.config.can.node_id to these ids, and
# start its firmware with --can-config this file. The README's bus budget says how many fit.
nodes:
  motor1_node_id: 4         # motor 1
  motor2_node_id: 5         # motor 2, the ball-screw shaft
  link_node_id: 6           # the link encoder
drives:
  heartbeat_rate_hz: 10.0
  encoder_rate_hz: 1000.0
  torques_rate_hz: 100.0
  watchdog_timeout_s: 0.05
master:
  heartbeat_timeout_s: 0.35
  bringup_timeout_s: 2.0
  read_timeout_s: 0.0008
