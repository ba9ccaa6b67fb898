# The ball screw seizes while the operator asks for a stiffer spring: the roller cannot move.
# The jam shows when the stiffen step asks the roller to move (0.1 s after it seized): the roller
# servo's reference runs control.jam_error_m ahead of a motor 2 that stands still, and after
# control.jam_time_s the firmware latches screw_jam and idles the drives (no NaN on the way).
name: screw_jam
hal: [sim, can]
end_s: 1.0
script:
  - {t_s: 0.05, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, label: hold}
  - {t_s: 0.6, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 300.0, label: stiffen}
faults:
  - {kind: jam, at_s: 0.5}
expect:
  faults: [screw_jam]
  safe: zero_torque
  within_cycles: 180          # from the seizure at 0.5 s: 100 cycles to the step, then 67 (measured: 167)
  can: {faults: [screw_jam], within_cycles: 95}   # 500 Hz: 50 cycles to the step, then 33 (measured: 83)
