# 5 % of the link's readings corrupted (a NaN position) for 0.2 s. Over LCM the NaN reaches the
# controller: bad feedback, drives off at once. On CAN the bus master refuses a frame with a
# non-finite value (counted as ignored; found by can_master_fuzz): the reading is only stale, and
# control goes on.
name: feedback_corrupt
hal: [sim, can]
seed: 5
end_s: 0.8
script:
  - {t_s: 0.05, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, label: hold}
faults:
  - {kind: corrupt, at_s: 0.5, until_s: 0.7, target: link, percent: 5}
expect:
  faults: [bad_feedback]
  safe: zero_torque
  within_cycles: 40
  can: {faults: [], safe: running, within_cycles: 0}
