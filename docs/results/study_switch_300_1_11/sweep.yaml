# The study's switch search (SPEC 5 Table 5.3, SPEC 6 "Switch: critical speed at which the
# peak |unloading ratio| reaches 0.8"): the loaded tank car through the diverging route of
# the 300-1/11 crossover at constant speed, over the fill ratios and the four cargo models
# of SPEC 3.5. 16 search instances x 8 runs (about 16 s simulated each).
#   tankcar sweep src/tankcar_analysis/config/sweeps/study_switch_300_1_11.yaml --workers N
# Peak unloading: wheel loads low-passed at 20 Hz (the study criteria set's filter,
# docs/analysis.md); the raw peak is kept beside it (max_abs_unloading_ratio_raw).
# Cargo: the load held constant at cargo.total_mass = 58 550 kg by the density (SPEC 2.1,
# SPEC 7 last bullet; the scenario's cargo section), water's viscosity at every fill (the
# switch chapter names no fluid); every fill with rigid cargo and each liquid model; the
# scenario's full 200 m exit tangent (no override shortens it). cargo_total_mass_kg records
# the load of every run from its bag.
format: 1
name: study_switch_300_1_11
description: >-
  Switch study (SPEC 5, 6), 300-1/11 crossover: the speed at which the peak wheel unloading
  reaches 0.8, over fill ratio (45/60/74/97 %) and cargo model, cargo load constant
  (58 550 kg).
scenario: ../../../tankcar_track/scenarios/study_switch_300_1_11.yaml
measures:
  - max_abs_unloading_ratio
  - max_abs_unloading_ratio_raw
  - max_abs_y_over_q
  - max_weinstock_ratio
  - max_abs_lateral_axle_force_N
  - max_abs_car_body_roll_deg
  - max_abs_slosh_lateral_force_N
  - cargo_total_mass_kg
searches:
  - name: switch_unloading_0_8
    parameter: track.speed.speed
    bracket: [10.0, 25.0]   # below the speeds at which the car derails (docs/sweeps.md)
    measure: max_abs_unloading_ratio
    threshold: 0.8          # SPEC 6: critical |unloading ratio| 0.8 (switch)
    passes: below
    tolerance: 0.25
    grid:
      cargo.fill_ratio: [0.45, 0.6, 0.74, 0.97]
      cargo.model: [rigid, pendulum, multimodal, multimodal_yaw]
