# The feedback arrives 2 ms late for 0.3 s (LCM: readings two cycles old, each still fresh): the
# readings' age over the usual passes control.reading_age_max_s, and after
# control.reading_age_time_s the firmware latches reading_age and idles the drives.
name: feedback_delay
hal: [sim]
end_s: 0.9
script:
  - {t_s: 0.05, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, label: hold}
faults:
  - {kind: delay, at_s: 0.5, until_s: 0.8, delay_ms: 2}
expect:
  faults: [reading_age]
  safe: zero_torque
  within_cycles: 25           # the two stale cycles of the onset, then reading_age_time_s (measured: 21)
