# The firmware process stopped (SIGSTOP) for 20 ms of wall time while the roller moves for a
# stiffness change (50 -> 500 N m/rad, link free), in real time: either it rides through, or the
# drives' watchdog idles them and the firmware reports the fault; never an overspeed, the roller on
# an end stop or the deflection past its limit (the stall checks of vsa_host.scenario).
name: stall_stiffness_20ms
hal: [sim]
end_s: 1.6
config: {control.feedback_timeout_s: 0.1, control.reading_age_max_s: 0.1}   # real time on a shared machine (late wake-ups of 20-30 ms), as vsa demo --realtime
# The first step clears what a real-time start may latch (the plant's first cycles, late wake-ups).
script:
  - {t_s: 0.15, mode: idle, clear_faults: true, label: clear}
  - {t_s: 0.2, mode: position, equilibrium_rad: 0.0, stiffness_Nm_per_rad: 50.0, label: soft}
  - {t_s: 0.8, mode: position, equilibrium_rad: 0.0, stiffness_Nm_per_rad: 500.0, label: stiffen}
faults:
  - {kind: stall, at_s: 0.82, duration_ms: 20}
expect:
  faults: []
  may_raise: [drive, feedback_timeout]
  safe: ride_or_idle
  within_cycles: 0
