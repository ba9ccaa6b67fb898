# The link encoder freezes at 0.5 s while the link holds at 0.1 rad; at 0.55 s the operator moves
# it to 0.3 rad. A frozen reading of a link at rest is not detectable (and does no harm); once
# motor 1 moves, the model's deflection (frozen link minus motor 1) grows while the link, free,
# follows with little deflection: motor 1's drive reports far less torque than the model's T
# needs, and with the link's reading unchanged for control.encoder_stuck_time_s the firmware
# latches encoder_stuck (suspect_shaft 2) and idles the drives. Idle, motor 1 coasts on against
# the frozen reading, so the estimated deflection then passes its limit too (a consequence).
name: encoder_stuck
hal: [sim, can]
end_s: 0.9
script:
  - {t_s: 0.05, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, label: hold}
  - {t_s: 0.55, mode: position, equilibrium_rad: 0.3, stiffness_Nm_per_rad: 100.0, label: move}
faults:
  - {kind: stuck_encoder, at_s: 0.5, until_s: 0.8, target: link}
expect:
  faults: [encoder_stuck]
  may_raise: [deflection_limit]
  safe: zero_torque
  within_cycles: 115          # from the freeze at 0.5 s: 50 cycles to the move, then 52 (measured: 101-102)
  can: {faults: [encoder_stuck], may_raise: [deflection_limit], within_cycles: 75}   # 500 Hz: 25 + the rise + 25 (torque_residual_time_s 50 ms there)
