# The plant simulator (sim_plant/plant, vsa/sim/plant_sim_config.h). SI units; every key is
# required, unknown keys are refused. The actuator itself (masses, spring, limits, encoders)
# comes from the actuator config (default_actuator.yaml); this file says how to simulate it.
integrator:
  substep_hz: 10000.0                  # fixed-step RK4 substeps per simulated second
drives:
  lag_s: 0.0002                        # first-order current-loop lag of both drives; 0 = none
  controller_rate_hz: 8000.0           # drive controller updates per second (ODrive: 8 kHz); 0 = every substep
  vel_limit_tolerance: 1.2             # overspeed error past this times the velocity limit; 0 = off
  motor1_vel_gain_Nm_per_rad_per_s: 5.0   # vel_gain: the torque-mode velocity limit's roll-off
  motor2_vel_gain_Nm_per_rad_per_s: 0.002
  motor2_pos_gain_per_s: 156.25        # position mode (the roller servo in the drive): pos_gain
  motor2_vel_integrator_gain_Nm_per_rad: 0.05  # and vel_integrator_gain (the master may set both)
  watchdog_timeout_s: 0.1              # LCM, real time: no motor command this long -> drives idle; 0 = off
sensors:
  seed: 1                              # of the Gaussian noise (an integer >= 1)
  position_noise_counts: 0.0           # std added before quantisation, in encoder counts
  motor1_velocity_noise_rad_per_s: 0.0 # std of each drive's velocity estimate
  motor2_velocity_noise_rad_per_s: 0.0
  link_velocity_noise_rad_per_s: 0.0
  feedback_latency_s: 0.0              # a whole number of substeps, at most 512 of them
  motor2_encoder_absolute: 0           # 1 absolute, in the ball screw's frame; 0 incremental: reads 0 at Reset
  encoder_offset_seed: 1               # 0: motor 1 and the link read 0 at q = 0; n >= 1: seeded offsets in (-pi, pi]
spring:
  model: 1                             # 1 elastica, tabulated (the truth); 2 small-deflection closed form
  table_x_r_points: 161                # table grid over the roller travel
  table_delta_points: 257              # table grid over |delta| at each x_r
  table_delta_range: 2.0               # table reach, in stress-limited deflections
  # The real spring, not the nominal one the firmware's table is made from (0 = nominal, bit for bit).
  # This copy of sim_plant.yaml differs from it only here: a drawn truth for identification work
  # (vsa spring error --sim-config config/sim_plant_perturbed.yaml: the nominal table's error against it).
  truth_seed: 3                        # 0 nominal; n >= 1 draws the three below, seeded with n (the plant prints them)
  truth_eh3_spread: 0.2                # leaves' E h^3 (stiffness) x a factor drawn uniformly in 1 +- this, in [0, 1)
  truth_leaf_spread: 0.05              # each leaf's E h^3: that factor x 1 +- this (uniform), in [0, 1); T, k x their mean
  truth_roller_offset_m: 0.0005        # rollers stand at x_r + an offset drawn in +- this, in [0, 0.002] m
  # A leaf breaking mid-session (the firmware's stiffness_mismatch; tests/scenarios/leaf_break.yaml):
  leaf_break_s: 0.0                    # plant time after start when leaves break; 0 = never (bit for bit the unbroken spring)
  leaf_break_count: 1                  # how many then carry nothing: T, k and F_ax x (n - this) / n; in [1, n_leaves]
mechanism:
  screw_smoothing_rad_per_s: 1.0       # motor-2 speed over which the screw's loss changes side
  roller_stop_stiffness_N_per_m: 1.0e8 # hard stops at spring.x_r_min_m / x_r_max_m
  roller_stop_damping_Ns_per_m: 5.0e4
  link_stop_stiffness_Nm_per_rad: 1.0e4 # hard stops at link.position_min_rad / max_rad
  link_stop_damping_Nms_per_rad: 5.0
initial:                               # Reset() starts here, at rest
  x_r_m: 0.035
  motor1_rad: 0.0
  link_rad: 0.0
  x_r_seed: 0                          # 0 at x_r_m; n >= 1 drawn uniformly in the roller travel, seeded with n
environment:
  kind: 1                              # 1 free link, 2 wall, 3 torque profile
  wall:
    angle_rad: 0.5
    direction: 1                       # 1: blocks the link above angle_rad; -1: below
    stiffness_Nm_per_rad: 2000.0
    damping_Nms_per_rad: 1.0
  torque_profile:                      # piecewise linear, held before the first and after the last point
    point_count: 4                     # then point_0 ... point_<count-1>, times increasing (at most 64)
    point_0: {t_s: 0.0, torque_Nm: 0.0}
    point_1: {t_s: 0.5, torque_Nm: 0.0}
    point_2: {t_s: 0.6, torque_Nm: 1.0}
    point_3: {t_s: 1.5, torque_Nm: 1.0}
