# 3 % of the cycles' feedback lost (seeded) for 0.3 s: isolated losses, ridden through.
name: feedback_drop_light
hal: [sim, can]
seed: 11
end_s: 0.9
script:
  - {t_s: 0.05, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, label: hold}
faults:
  - {kind: drop, at_s: 0.5, until_s: 0.8, percent: 3}
expect:
  faults: []
  safe: running
  within_cycles: 0
