# 40 % of the cycles' feedback lost (seeded) for 50 ms: three in a row come soon, and latch the fault.
name: feedback_drop_heavy
hal: [sim, can]
seed: 3
end_s: 0.6
script:
  - {t_s: 0.05, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, label: hold}
faults:
  - {kind: drop, at_s: 0.5, until_s: 0.55, percent: 40}
expect:
  faults: [feedback_timeout]
  safe: zero_torque
  within_cycles: 60
