# The empty-wagon hunting critical speed (SPEC 5: 0.2 m/s^2 from 40 m/s; SPEC 7: "critical
# (saddle-node) speed about 15-16.5 m/s"): the empty wagon kicked by 5 mm / 9 m at 40 m/s,
# decelerating at 0.2 m/s^2 to 6 m/s (170 s).
#   tankcar sweep src/tankcar_analysis/config/sweeps/study_empty_wagon_saddle_node.yaml
format: 1
name: study_empty_wagon_saddle_node
description: >-
  Empty-wagon hunting (SPEC 5, 7): the critical (saddle-node) speed at which the hunting
  cycle dies during a 0.2 m/s^2 deceleration from 40 m/s.
scenario: ../../../tankcar_track/scenarios/study_empty_wagon_saddle_node.yaml
cases:
  - {track.speed.deceleration: 0.2}
measures:
  - saddle_node_speed_m_per_s
  - hunting_peak_amplitude_m
  - max_wheelset_lateral_amplitude_m
report:
  references:
    saddle_node_speed_m_per_s:
      range: [15.0, 16.5]
      source: "SPEC 7: critical (saddle-node) speed about 15-16.5 m/s (empty wagon)"
