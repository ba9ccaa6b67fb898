# The firmware process stopped (SIGSTOP) for 20 ms of wall time while it holds 250 N m/rad
# against a wall (equilibrium 0.035 rad into it), in real time: either it rides through, or the
# drives' watchdog idles them and the firmware reports the fault; never an overspeed, the roller on
# an end stop or the deflection past its limit (the stall checks of vsa_host.scenario).
name: stall_wall_20ms
hal: [sim]
end_s: 1.6
wall_rad: 0.3
config: {control.feedback_timeout_s: 0.1, control.reading_age_max_s: 0.1}   # real time on a shared machine (late wake-ups of 20-30 ms), as vsa demo --realtime
# The first step clears what a real-time start may latch (the plant's first cycles, late wake-ups).
script:
  - {t_s: 0.15, mode: idle, clear_faults: true, label: clear}
  - {t_s: 0.2, mode: position, equilibrium_rad: 0.335, stiffness_Nm_per_rad: 250.0, label: press}
faults:
  - {kind: stall, at_s: 1.0, duration_ms: 20}
expect:
  faults: []
  may_raise: [drive, feedback_timeout]
  safe: ride_or_idle
  within_cycles: 0
