# The link presses against a wall at 0.3 rad (equilibrium 0.335 rad at 250 N m/rad: T about
# 8.7 N m) when, at 0.5 s, one of the eight leaves breaks: the spring now gives 7/8 of the torque
# its table says for the same deflection (and the wall holds the deflection). Motor 1's drive
# reports 12.5 % less torque than the table's T needs; the torque residual's bound (0.5 N m +
# 0.3 |T|) does not see it, the stiffness ratio does: it leaves its 6 % margin after ~33 ms and
# the firmware latches stiffness_mismatch stiffness_time_s (50 ms) later and idles the drives.
# The check is armed on the nominal table here (control.stiffness_check_nominal_table 1, as
# shipped: this plant's spring is the nominal one). Sim only: the vcan tier's plant runs the
# closed-form spring, whose stiffness is not the table's elastica, and its actuator does not arm
# the check on the nominal table.
name: leaf_break
hal: [sim]
end_s: 0.9
wall_rad: 0.3
config: {control.stiffness_check_nominal_table: 1}
script:
  - {t_s: 0.05, mode: position, equilibrium_rad: 0.335, stiffness_Nm_per_rad: 250.0, label: press}
faults:
  - {kind: leaf_break, at_s: 0.5, leaves: 1}
expect:
  faults: [stiffness_mismatch]
  safe: zero_torque
  within_cycles: 100          # from the break at 0.5 s: the ratio out of its margin, then 50 cycles
