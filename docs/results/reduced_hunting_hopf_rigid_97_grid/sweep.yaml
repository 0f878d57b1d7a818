# Check of study_hunting_hopf's bisection for the rigid cargo at 97 % fuel (Hopf speed
# 41.13 +- 0.12 m/s there): the same runs (5 mm / 11 m kick, 30 s at constant speed, cargo
# load 58 550 kg) on a 0.25-0.5 m/s grid of speeds across and above the bisection's
# bracket. The bisection assumes one crossing of the growth threshold in its bracket
# (docs/sweeps.md, "Searches"); single runs at 41.5 and 42.0 m/s decayed while 41.25 and
# 41.75 m/s grew, so the grid says how sharp the boundary is.
#   tankcar sweep src/tankcar_analysis/config/sweeps/reduced_hunting_hopf_rigid_97_grid.yaml \
#       --workers 2 --out sweeps/reduced_hunting_hopf_rigid_97_grid
format: 1
name: reduced_hunting_hopf_rigid_97_grid
description: >-
  REDUCED: loaded tank car, rigid cargo at 97 % fuel (58 550 kg), 5 mm / 11 m kick at
  constant speed (SPEC 5, 6): growth of the kick on a grid of speeds from 41 to 43.5 m/s,
  a check of the Hopf bisection's single-crossing assumption.
scenario: ../../../tankcar_track/scenarios/study_hunting_hopf.yaml
overrides:
  cargo.model: rigid
  cargo.fluid: fuel
  cargo.fill_ratio: 0.97
grid:
  track.speed.speed: [41.0, 41.25, 41.5, 41.75, 42.0, 42.25, 42.5, 43.0, 43.5]
measures:
  - hunting_growth_ratio
  - hunting_early_amplitude_m
  - hunting_late_amplitude_m
  - hunting_late_frequency_hz
  - cargo_total_mass_kg
report:
  reduced: >-
    One cargo model and fill (rigid, 97 % fuel) and a grid of nine constant speeds around
    the bisection's result instead of the bisection over 15-45 m/s: a check of the search,
    not a replacement for it.
  full_study: study_hunting_hopf.yaml
