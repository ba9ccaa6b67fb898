# A 40 N m blow on the link for 30 ms at 100 N m/rad: the deflection passes its stress limit
# (and the link spins up past the speed limit): the firmware turns the drives off.
name: link_impact
hal: [sim, can]
end_s: 0.8
script:
  - {t_s: 0.05, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, label: hold}
faults:
  - {kind: impact, at_s: 0.5, until_s: 0.53, torque_Nm: 40.0}
expect:
  faults: [deflection_limit, overspeed]
  safe: zero_torque
  within_cycles: 30
