# REDUCED case of study_hunting_saddle_node.yaml: the loaded car with rigid cargo only, at
# the two fills where it hunts (74 % water, 97 % fuel), the deceleration started at 45 m/s
# instead of 40 m/s and ended at 25 m/s (3500 m of the 3800 m route). Why: this model's Hopf
# speeds of these cars are 43.24 m/s and 41.13 m/s (docs/results/study_hunting_hopf) and a
# 5 mm kick at 40-43 m/s decays there, so SPEC 5's start at 40 m/s starts no limit cycle to
# follow down; at 45 m/s both run in a 4.3-4.4 mm cycle. The other ten cases of the study
# file show no growth up to 45 m/s (same table): no cycle to follow from any start there.
#   tankcar sweep src/tankcar_analysis/config/sweeps/reduced_hunting_saddle_node_rigid.yaml \
#       --workers 2 --out sweeps/reduced_hunting_saddle_node_rigid
format: 1
name: reduced_hunting_saddle_node_rigid
description: >-
  REDUCED: loaded tank car with rigid cargo at 74 % (water) and 97 % (fuel), cargo load
  58 550 kg, 5 mm / 11 m kick at 45 m/s, 0.2 m/s^2 deceleration to 25 m/s (SPEC 5, 6): the
  speed at which the hunting cycle dies.
scenario: ../../../tankcar_track/scenarios/study_hunting_saddle_node.yaml
overrides:
  cargo.model: rigid
  track.speed.initial_speed: 45.0
  track.speed.final_speed: 25.0
cases:
  - {cargo.fluid: water, cargo.fill_ratio: 0.74}
  - {cargo.fluid: fuel, cargo.fill_ratio: 0.97}
measures:
  - saddle_node_speed_m_per_s
  - hunting_peak_amplitude_m
  - cargo_total_mass_kg
report:
  reduced: >-
    Rigid cargo only, at 74 % and 97 %, the fills where this model's loaded car hunts below
    45 m/s; the deceleration starts at 45 m/s (above both Hopf speeds, 43.24 and 41.13 m/s)
    instead of 40 m/s and ends at 25 m/s instead of 10 m/s (the 3800 m route): 100 s
    simulated per run instead of 150 s.
  full_study: study_hunting_saddle_node.yaml
