# A flood: 4 commands a cycle for 0.2 s (seeded; 10 % not finite, 10 % out of range): each is
# refused or clamped as one, the loop runs on, no fault, no NaN.
name: command_flood
hal: [sim, can]
seed: 2
end_s: 0.9
script:
  - {t_s: 0.05, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, label: hold}
faults:
  - {kind: command_flood, at_s: 0.5, until_s: 0.7, per_cycle: 4}
expect:
  faults: []
  safe: running
  within_cycles: 0
