# The study's curving response (SPEC 5 curve, SPEC 7 "car body roll oscillation 0.90-1.04 Hz
# at the entry of the 600 m curve" for rigid cargo; qualitative: lower fills give larger car
# body roll with liquid cargo): the loaded tank car through the 600 m curve WITH 0.0736 m
# cant (SPEC 5) at 25 m/s (cant deficiency v^2/Rc - g cant / 1.5 m = 0.56 m/s^2), over
# fill ratio 40-95 % and the four cargo models. Measures
# (tankcar_analysis.sweeps.curving_measures): steady car body roll over the second half of the
# constant-radius arc, the roll frequency over the arc, the outer wheels' steady unloading
# and their minimum, Y/Q; the results document derives the steady roll of each liquid model
# over the rigid one at the same fill (steady_roll_ratio_liquid_to_rigid).
# Decision (SPEC silent on the curving speed): 25 m/s, as the file without cant
# study_curving_600_roll.yaml; here 8 m/s above the 17 m/s balance speed.
# Cargo load constant at cargo.total_mass = 58 002 kg (569 kN / 9.81 m/s^2: the curving
# chapter's weight, SPEC 7 last bullet), water viscosity (the curving chapter names no fluid).
#   tankcar sweep src/tankcar_analysis/config/sweeps/study_curving_600_cant_roll.yaml \
#       --workers N
format: 1
name: study_curving_600_cant_roll
description: >-
  Curving study (SPEC 5, 6, 7), 600 m curve with 0.0736 m cant at 25 m/s: steady car body
  roll (liquid against rigid), roll frequency, outer-wheel unloading and Y/Q over fill ratio
  (40-95 %) and cargo model, cargo load constant (569 kN).
scenario: ../../../tankcar_track/scenarios/study_curve_600.yaml
overrides:
  track.speed.speed: 25.0
  track.route.1.cant: 0.0736   # SPEC 5: cant 0 or 0.0736 m
grid:
  cargo.fill_ratio: [0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95]
  cargo.model: [rigid, pendulum, multimodal, multimodal_yaw]
measures:
  - steady_car_body_roll_outward_deg
  - car_body_roll_oscillation_deg
  - car_body_roll_frequency_hz
  - steady_outer_wheel_unloading_ratio
  - min_outer_wheel_unloading_ratio
  - min_inner_wheel_unloading_ratio
  - max_abs_y_over_q
  - max_abs_slosh_lateral_force_N
  - cargo_total_mass_kg
report:
  references:
    car_body_roll_frequency_hz:
      range: [0.90, 1.04]
      source: >-
        SPEC 7: loaded car with rigid cargo, car body roll oscillation 0.90-1.04 Hz at the
        entry of the 600 m curve (a target for the rigid rows only)
