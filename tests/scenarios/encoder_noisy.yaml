# Motor 1's encoder gets 2 mrad of Gaussian noise (seeded) for 0.3 s while the link holds: its
# innovation against the drive's velocity (rms over control.encoder_noise_window_s) passes
# control.encoder_noise_max_motor1_rad, and the firmware latches encoder_noise (suspect_shaft 0)
# and idles the drives, before the noise reaches the torque.
name: encoder_noisy
hal: [sim, can]
seed: 9
end_s: 0.9
script:
  - {t_s: 0.05, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, label: hold}
faults:
  - {kind: noisy_encoder, at_s: 0.5, until_s: 0.8, target: motor1, std_rad: 0.002}
expect:
  faults: [encoder_noise]
  safe: zero_torque
  within_cycles: 10           # measured: 3-4 (sim), 3 (CAN)
