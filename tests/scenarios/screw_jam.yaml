# The ball screw seizes while the operator asks for a stiffer spring: the roller cannot move.
# The firmware keeps control of the link (no fault, no NaN); motor 2's loop stays bounded.
name: screw_jam
hal: [sim, can]
end_s: 1.0
script:
  - {t_s: 0.05, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, label: hold}
  - {t_s: 0.6, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 300.0, label: stiffen}
faults:
  - {kind: jam, at_s: 0.5}
expect:
  faults: []
  safe: running
  within_cycles: 0
