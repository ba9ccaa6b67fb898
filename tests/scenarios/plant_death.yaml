# The plant (LCM server) or the drives (CAN) die for good while holding: no feedback, ever again.
name: plant_death
description: the plant dies while the firmware holds 0.1 rad at 100 N m/rad
hal: [sim, can]
end_s: 0.54
script:
  - {t_s: 0.05, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, label: hold}
faults:
  - {kind: death, at_s: 0.5}
expect:
  faults: [feedback_timeout]
  safe: zero_torque
  within_cycles: 3
