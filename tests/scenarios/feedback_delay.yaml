# The feedback arrives 2 ms late for 0.3 s (LCM: readings two cycles old): the firmware rides through.
name: feedback_delay
hal: [sim]
end_s: 0.9
script:
  - {t_s: 0.05, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, label: hold}
faults:
  - {kind: delay, at_s: 0.5, until_s: 0.8, delay_ms: 2}
expect:
  faults: []
  safe: running
  within_cycles: 0
