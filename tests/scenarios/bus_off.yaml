# The bus goes off for 0.2 s (every node silent), then comes back: a fault latched within 3
# cycles, kept until the operator clears it, then operation resumes.
name: bus_off
hal: [can]
end_s: 1.3
script:
  - {t_s: 0.05, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, label: hold}
  - {t_s: 1.0, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, clear_faults: true, label: clear}
faults:
  - {kind: bus_off, at_s: 0.5, until_s: 0.53}
expect:
  faults: [feedback_timeout]
  may_raise: [drive]
  safe: zero_torque
  within_cycles: 3
  resumes: true
