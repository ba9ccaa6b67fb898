# The operator goes silent at 0.4 s (no command, no heartbeat): after command_watchdog_s (0.3 s
# here) the watchdog holds (watchdog_mode 1), drives still on, no fault.
name: operator_silent
hal: [sim, can]
end_s: 0.9
config: {control.command_watchdog_s: 0.3}
script:
  - {t_s: 0.05, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, label: hold}
faults:
  - {kind: operator_silent, at_s: 0.4}
expect:
  faults: []
  safe: hold
  within_cycles: 2
