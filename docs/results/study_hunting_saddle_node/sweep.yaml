# The study's hunting critical speed (SPEC 5 "constant deceleration (0.2 m/s2 in the hunting
# study, from 40 m/s down)", SPEC 6 "critical speed (saddle-node: the speed at which the
# limit cycle dies while slowly decelerating)"): the loaded tank car kicked by 5 mm / 11 m
# at 40 m/s, decelerating at 0.2 m/s^2 to 10 m/s (150 s each). SPEC gives no value for the
# loaded car.
# Cargo: the three fluids of SPEC Table 3.1 at their fills (cases: fill and fluid go
# together) times the four cargo models (grid), the load held constant at
# cargo.total_mass = 58 550 kg by the density (SPEC 2.1, SPEC 7 last bullet).
#   tankcar sweep src/tankcar_analysis/config/sweeps/study_hunting_saddle_node.yaml
format: 1
name: study_hunting_saddle_node
description: >-
  Hunting study (SPEC 5, 6), loaded tank car, critical (saddle-node) speed from a 0.2 m/s^2
  deceleration from 40 m/s, for the fluids and fills of SPEC Table 3.1 and the four cargo
  models, cargo load constant (58 550 kg).
scenario: ../../../tankcar_track/scenarios/study_hunting_saddle_node.yaml
cases:
  - {cargo.fluid: sulphuric_acid, cargo.fill_ratio: 0.45}
  - {cargo.fluid: water, cargo.fill_ratio: 0.74}
  - {cargo.fluid: fuel, cargo.fill_ratio: 0.97}
grid:
  cargo.model: [rigid, pendulum, multimodal, multimodal_yaw]
measures:
  - saddle_node_speed_m_per_s
  - hunting_peak_amplitude_m
  - cargo_total_mass_kg
