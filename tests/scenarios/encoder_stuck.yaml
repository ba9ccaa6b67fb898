# The link encoder freezes for 0.3 s. Not detectable from one frozen reading (a held link reads
# the same): the firmware keeps control, no fault, no NaN.
name: encoder_stuck
hal: [sim, can]
end_s: 0.9
script:
  - {t_s: 0.05, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, label: hold}
faults:
  - {kind: stuck_encoder, at_s: 0.5, until_s: 0.8, target: link}
expect:
  faults: []
  safe: running
  within_cycles: 0
