# The default actuator of the product (docs/design.md, The default actuator). SI units; every key is required.
# The firmware's spring table is generated from this file at build time
# (CMake option VSA_ACTUATOR_CONFIG), and the firmware refuses a config whose
# spring section does not match its table.
spring:
  n_leaves: 8
  youngs_modulus_Pa: 200.0e9
  width_m: 0.010
  thickness_m: 0.001
  length_m: 0.060
  lever_radius_m: 0.030
  sigma_allow_Pa: 1.0e9
  x_r_min_m: 0.015
  x_r_max_m: 0.055
ball_screw:
  lead_m_per_rev: 0.002
  efficiency: 0.9
  home_offset_m: 0.015      # x_r at q_m2 = 0
motor1:                     # referred to the gearbox output
  inertia_kgm2: 0.01
  damping_Nms_per_rad: 0.05
  torque_limit_Nm: 30.0
  speed_limit_rad_per_s: 20.0
  torque_constant_Nm_per_A: 2.0
  winding_resistance_Ohm: 0.5
motor2:                     # drives the ball screw directly
  inertia_kgm2: 5.0e-6
  damping_Nms_per_rad: 2.0e-6
  torque_limit_Nm: 0.1
  speed_limit_rad_per_s: 600.0
  torque_constant_Nm_per_A: 0.02
  winding_resistance_Ohm: 1.0
link:
  inertia_kgm2: 0.005
  damping_Nms_per_rad: 0.001
  position_min_rad: -3.0
  position_max_rad: 3.0
encoders:
  link_counts_per_rev: 131072
  motor1_counts_per_rev: 16384
  motor2_counts_per_rev: 4096
control:                    # the firmware's cycle (vsa/config/control_config.h)
  rate_hz: 1000.0
  telemetry_rate_hz: 1000.0
  command_watchdog_s: 0.5   # command silence before watchdog_mode is entered
  feedback_timeout_s: 0.003 # no fresh feedback this long: latched fault, drives off
  watchdog_mode: 1          # 1 hold, 0 idle
  drive_ready_timeout_s: 0.1
  equilibrium_speed_rad_per_s: 5.0
  equilibrium_accel_rad_per_s2: 100.0
  equilibrium_smoothing_rad_per_s: 40.0
  lqr_motor_error_rad: 0.01 # LQR weights (Bryson): state sizes that cost lqr_torque_Nm
  lqr_motor_speed_rad_per_s: 1.0
  lqr_link_error_rad: 0.01
  lqr_link_speed_rad_per_s: 1.0
  lqr_integral_rad_s: 0.0005
  lqr_torque_Nm: 2.0
  motor1_integral_limit_Nm: 50.0
  motor1_feedback_latency_s: 0.001  # the loop delay motor 1's LQR is designed for: feedback age + transport (<= 4 periods)
  speed_foldback_fraction: 0.98
  link_load_observer_hz: 20.0
  stiffness_slew_Nm_per_rad_per_s: 20000.0
  roller_speed_fraction: 0.97
  roller_torque_fraction: 0.95
  motor2_bandwidth_rad_per_s: 250.0
  motor2_damping_ratio: 0.8
  roller_servo: 2                   # motor 2's position loop: 1 host (torque each cycle), 2 the drive's position mode
  roller_delta_filter_hz: 20.0      # low-pass on the deflection the stiffness inverse sees (0 off)
  roller_target_deadband_m: 5.0e-6  # steady stiffness: the roller target moves past this band only
  deflection_use_fraction: 0.9
  deflection_fault_margin: 0.1
  roller_fault_margin_m: 0.001
  link_fault_margin_rad: 0.1
  overspeed_fault_margin: 0.2
  sweep_period_min_s: 0.5
  sweep_period_max_s: 3600.0
  zero_rest_speed_rad_per_s: 0.05   # the zero command: motor 1 and the link at rest, slower than this
  jam_error_m: 0.001                # screw jam: the roller this far behind its servo's reference with
  jam_time_s: 0.05                  #   motor 2 still (< 5 % of its speed limit) this long: fault screw_jam
  reading_age_max_s: 0.0015         # plausibility (docs/design.md): fresh readings older than usual by more
  reading_age_time_s: 0.02          #   than this, this long: fault reading_age
  encoder_noise_window_s: 0.02      # each encoder's innovation against its drive's velocity, rms over this
  encoder_noise_max_motor1_rad: 0.001  #   window, above its bound: fault encoder_noise
  encoder_noise_max_motor2_rad: 0.0  #   0: not judged: motor 2's own dynamics (the screw's end stops, the drive's
                                    #   position loop) leave tens of mrad a period off the trapezoid
  encoder_noise_max_link_rad: 0.001
  torque_residual_Nm: 0.5           # motor 1's equation with its drive's torque and T, off by more than
  torque_residual_fraction: 0.3     #   this + fraction * |T| for time_s: fault torque_residual, or
  torque_residual_time_s: 0.01      #   encoder_stuck with motor 1's or the link's reading frozen
                                    #   (it needs motor 1's torque reported every cycle: docs/design.md)
  torque_residual_hz: 50.0          #   (unchanged for encoder_stuck_time_s); the residual's low-pass
  encoder_stuck_time_s: 0.01
  stiffness_min_torque_Nm: 2.0      # the spring's torque from motor 1's equation over the table's T, judged
  stiffness_ratio_tau_s: 0.05       #   where |T| >= this, low-passed: the online stiffness (ratio x k);
  stiffness_margin: 0.06            #   |ratio - 1| beyond this for time_s: fault stiffness_mismatch (a broken
  stiffness_time_s: 0.05            #   leaf: 1 of 8 makes it 0.875), armed on an identified spring table, or
  stiffness_check_nominal_table: 0  #   1: on the nominal one too; 0 here: a real spring is not nominal
                                    #   until identified (the sessions on the simulated plant with its
                                    #   nominal spring set 1: docs/design.md, Plausibility)
homing:                     # the ball screw's zero (docs/design.md, Homing)
  required: 1               # 1: the screw encoder is incremental: stiffness refused until homed; 0 absolute
  at_startup: 1             # 1: home once feedback is there, before any command; 0 on request only
  direction: 1              # 1 toward spring.x_r_max_m (the soft end), -1 toward x_r_min_m
  stop_x_r_m: 0.055         # the roller's position at that end stop
  speed_m_per_s: 0.02       # approach speed
  torque_limit_Nm: 0.03     # motor 2's torque in the approach: bounds the stop's force
  stall_speed_fraction: 0.2 # the stop: speed below this fraction of the approach speed
  stall_time_s: 0.02        #   with the torque at its limit, this long
  backoff_m: 0.002          # then back this far from the stop
  timeout_s: 3.0            # the whole procedure; longer: fault homing, drives off
