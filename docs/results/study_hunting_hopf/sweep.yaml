# The study's hunting search, Hopf point (SPEC 5 tangent with a 5 mm / 11 m disturbance,
# SPEC 6 "Hopf point: lowest speed at which a disturbance grows to a limit cycle"): the
# loaded tank car at increasing constant speeds, 30 s each; grown = the leading wheelset's
# late amplitude is at least half its early amplitude (hunting_growth_ratio >= 0.5,
# tankcar_analysis.sweeps.study_measures). SPEC gives no value for the loaded car.
# Cargo: the three fluids of SPEC Table 3.1 at their fills (45 % sulphuric acid, 74 % water,
# 97 % fuel; cargo.fluid sets the viscosity), the load held constant at cargo.total_mass =
# 58 550 kg by the density (SPEC 2.1, SPEC 7 last bullet; the scenario's cargo section).
# One search per fluid: a search grid is a cartesian product, and fill and fluid go
# together.
#   tankcar sweep src/tankcar_analysis/config/sweeps/study_hunting_hopf.yaml --workers N
format: 1
name: study_hunting_hopf
description: >-
  Hunting study (SPEC 5, 6), loaded tank car, Hopf point: the lowest constant speed at which
  a 5 mm / 11 m kick grows to a limit cycle, for the fluids and fills of SPEC Table 3.1 and
  the four cargo models, cargo load constant (58 550 kg).
scenario: ../../../tankcar_track/scenarios/study_hunting_hopf.yaml
measures:
  - hunting_growth_ratio
  - hunting_early_amplitude_m
  - hunting_late_amplitude_m
  - hunting_late_frequency_hz
  - cargo_total_mass_kg
searches:
  - name: hopf_speed_sulphuric_acid_45
    parameter: track.speed.speed
    bracket: [15.0, 45.0]
    measure: hunting_growth_ratio
    threshold: 0.5          # sweeps.study_measures.GROWTH_THRESHOLD: below = the kick decays
    passes: below
    tolerance: 0.25
    grid:
      cargo.fluid: [sulphuric_acid]
      cargo.fill_ratio: [0.45]
      cargo.model: [rigid, pendulum, multimodal, multimodal_yaw]
  - name: hopf_speed_water_74
    parameter: track.speed.speed
    bracket: [15.0, 45.0]
    measure: hunting_growth_ratio
    threshold: 0.5
    passes: below
    tolerance: 0.25
    grid:
      cargo.fluid: [water]
      cargo.fill_ratio: [0.74]
      cargo.model: [rigid, pendulum, multimodal, multimodal_yaw]
  - name: hopf_speed_fuel_97
    parameter: track.speed.speed
    bracket: [15.0, 45.0]
    measure: hunting_growth_ratio
    threshold: 0.5
    passes: below
    tolerance: 0.25
    grid:
      cargo.fluid: [fuel]
      cargo.fill_ratio: [0.97]
      cargo.model: [rigid, pendulum, multimodal, multimodal_yaw]
