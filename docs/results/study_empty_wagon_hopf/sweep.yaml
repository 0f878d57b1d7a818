# The empty-wagon hunting search, Hopf point (SPEC 5: 5 mm / 9 m disturbance; SPEC 7:
# "hunting sets in at about 23 m/s under a 5 mm disturbance and decays at 17 m/s"): the empty
# wagon (1/40 rail inclination, mu 0.25) at increasing constant speeds, 30 s each.
#   tankcar sweep src/tankcar_analysis/config/sweeps/study_empty_wagon_hopf.yaml --workers N
format: 1
name: study_empty_wagon_hopf
description: >-
  Empty-wagon hunting (SPEC 5, 7), Hopf point: the lowest constant speed at which a
  5 mm / 9 m kick grows to a limit cycle.
scenario: ../../../tankcar_track/scenarios/study_empty_wagon_hopf.yaml
measures:
  - hunting_growth_ratio
  - hunting_early_amplitude_m
  - hunting_late_amplitude_m
  - hunting_late_frequency_hz
searches:
  - name: hopf_speed
    parameter: track.speed.speed
    bracket: [14.0, 30.0]
    measure: hunting_growth_ratio
    threshold: 0.5          # sweeps.study_measures.GROWTH_THRESHOLD: below = the kick decays
    passes: below
    tolerance: 0.25
    report:
      reference:
        value: 23.0
        source: "SPEC 7: hunting sets in at about 23 m/s under a 5 mm disturbance, decays at 17 m/s"
