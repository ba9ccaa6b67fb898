# The CAN bus between the firmware and its three ODrive nodes (CAN Simple, firmware 0.6.x).
# Read by both ends: the firmware's SocketCAN HAL and the drive emulator (vsa_can_drives),
# which sets its nodes up from `drives` as one would configure real ODrives. SI units; every
# key is required, unknown keys are refused.
nodes:
  motor1_node_id: 1         # motor 1, positions at the gearbox output
  motor2_node_id: 2         # motor 2, the ball-screw shaft
  link_node_id: 3           # the link encoder: estimates and heartbeats only
drives:
  heartbeat_rate_hz: 10.0   # <axis>.config.can.heartbeat_msg_rate_ms = 100
  encoder_rate_hz: 1000.0   # <axis>.config.can.encoder_msg_rate_ms = 1
  torques_rate_hz: 100.0    # <axis>.config.can.torques_msg_rate_ms = 10; 0 = off
  watchdog_timeout_s: 0.05  # <axis>.config.watchdog_timeout (and enable_watchdog = True)
master:
  heartbeat_timeout_s: 0.35 # a node is lost after this long without heartbeat or estimate
  bringup_timeout_s: 2.0    # Start() gives up after this
  read_timeout_s: 0.0008    # Read() waits at most this for fresh estimates of every node
