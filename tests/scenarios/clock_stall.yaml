# The plant's clock stalls for 0.1 s (readings keep their timestamp): no fresh feedback, a
# feedback timeout after 3 stale cycles, drives off; cleared and resumed by the operator. The
# first cycle's reading is still new (the clock stands at its time), so stale from the second:
# 1 + 3 cycles.
name: clock_stall
hal: [sim]
end_s: 1.3
script:
  - {t_s: 0.05, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, label: hold}
  - {t_s: 1.0, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, clear_faults: true, label: clear}
faults:
  - {kind: clock_stall, at_s: 0.5, until_s: 0.6}
expect:
  faults: [feedback_timeout]
  safe: zero_torque
  within_cycles: 4
  resumes: true
