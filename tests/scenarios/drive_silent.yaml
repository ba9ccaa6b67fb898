# Motor 2's drive stops answering for 30 ms (on LCM the plant's answers stop), then comes back;
# the fault stays latched until the operator clears it, then operation resumes.
name: drive_silent
hal: [sim, can]
end_s: 1.3
script:
  - {t_s: 0.05, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, label: hold}
  - {t_s: 1.0, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, clear_faults: true, label: clear}
faults:
  - {kind: silent, at_s: 0.5, until_s: 0.53, target: motor2}
expect:
  faults: [feedback_timeout]
  safe: zero_torque
  within_cycles: 3
  resumes: true
