# Motor 1's encoder gets 2 mrad of Gaussian noise (seeded) for 0.3 s: the firmware keeps control.
name: encoder_noisy
hal: [sim, can]
seed: 9
end_s: 0.9
script:
  - {t_s: 0.05, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, label: hold}
faults:
  - {kind: noisy_encoder, at_s: 0.5, until_s: 0.8, target: motor1, std_rad: 0.002}
expect:
  faults: []
  safe: running
  within_cycles: 0
