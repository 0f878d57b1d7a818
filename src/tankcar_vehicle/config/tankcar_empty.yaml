# Tank car on two three-piece freight bogies: EMPTY car (no cargo).
# Source of every number: ../shared/SPEC.md (the study's tables) unless marked ASSUMPTION.
# Units: SI unless the key's suffix says otherwise (_mm, _deg, _kN_per_m, _MN_per_m,
# _kNs_per_m, _kNm_per_rad, _mm_per_s, _kg, _kgm2, _m).
# Positions are the FREE STATE (springs at free length, every contact touching with zero
# force); the car settles from it into static equilibrium (docs/vehicle.md, "Geometry").
name: tankcar_empty

geometry:
  bogie_centre_distance_m: 9.13        # SPEC 2.1 (switch study; 8.65 in the hunting study)
  wheelbase_m: 1.85                    # SPEC 2.1
  wheel_radius_m: 0.475                # SPEC 2.1
  side_frame_lateral_m: 0.978          # SPEC 2.1 Table (side frame / wedge y = +/-0.978 m)

bodies:
  car_body:                            # SPEC 2.1 Table, empty tank
    mass_kg: 12400
    inertia_kgm2: [21840, 74785, 87666]
    cg_height_m: 1.910
  bolster:                             # SPEC 2.1 Table
    mass_kg: 596
    inertia_kgm2: [323, 7.25, 326.3]
    cg_height_m: 0.701                 # SPEC: 0.701 empty (free-state value, see docs)
  side_frame:                          # SPEC 2.1 Table
    mass_kg: 526.3
    inertia_kgm2: [13.6, 175, 161.8]
    cg_height_m: 0.480
  wedge:                               # SPEC 2.1 Table
    mass_kg: 21.6
    inertia_kgm2: [0.080, 0.103, 0.102]
    cg_height_m: 0.555                 # SPEC: 0.555 empty
    x_from_bogie_centre_m: 0.335
  wheelset:                            # SPEC 2.1 Table
    mass_kg: 1500
    inertia_kgm2: [925, 200, 925]
    cg_height_m: 0.475                 # axle height = wheel radius

cargo:
  model: none                          # empty car: no cargo
  tank_radius_m: 1.4                   # SPEC 2.1
  tank_length_m: 12.0                  # SPEC 2.1
  tank_axis_height_m: 2.15             # SPEC 2.1 default (parameter)

springs:
  height_m: 0.256                      # SPEC 2.2, spring height H
  steel:                               # ASSUMPTION: spring steel E = 206 GPa, nu = 0.3,
    youngs_modulus_GPa: 206.0          # G = E / (2 (1 + nu)) = 79.2 GPa; reproduces
    poisson_ratio: 0.3                 # Table 2.2 from the coil formulas [2.2] (docs)
  inner_coil: {wire_diameter_mm: 20, mean_coil_radius_mm: 56, active_coils: 6.45}   # SPEC 2.2
  outer_coil: {wire_diameter_mm: 30, mean_coil_radius_mm: 85, active_coils: 4}      # SPEC 2.2
  wedge_set:                           # SPEC Table 2.2, one wedge spring set
    kz_kN_per_m: 585
    kxy_kN_per_m: 479
    ktheta_kNm_per_rad: 12
    kbeta_kNm_per_rad: 12
    kpsi_kNm_per_rad: 5
    extra_free_length_mm: 0            # SPEC 2.2 variant: +10 mm
    top_below_wedge_cg_fraction: 0.333333  # spring seat = wedge bottom (triangle centroid)
  bolster_nest:                        # SPEC Table 2.2, one nest of 5 sets (per bolster end)
    kz_kN_per_m: 2930
    kxy_kN_per_m: 2397
    ktheta_kNm_per_rad: 73             # about x
    kbeta_kNm_per_rad: 97              # about y
    kpsi_kNm_per_rad: 25
    extra_free_length_mm: 0
    top_height_m: 0.580                # ASSUMPTION: bolster spring seat height (free state)

wedge:
  angle_deg: 45                        # SPEC 2.3 baseline (Table 2.4 Type I); see docs for
                                       # the definition (sloped face vs horizontal)
  face_height_m: 0.18                  # ASSUMPTION (SPEC 2.3: typical 0.15-0.2 m)
  face_width_m: 0.16                   # ASSUMPTION (SPEC 2.3: typical 0.15-0.2 m)
  point_inset_fraction: 0.1            # ASSUMPTION: contact points 10 % in from the edges
  side_wall_gap_mm: 1.0                # SPEC 2.3

contact_pairs:                         # SPEC Table 2.3
  wedge_bolster:
    stiffness_MN_per_m: 58
    damping_kNs_per_m: 6.98
    mu_static: 0.12
    mu_kinetic: 0.10
    stribeck_exponent: 1
    stribeck_velocity_mm_per_s: 1
  wedge_side_frame:
    stiffness_MN_per_m: 58
    damping_kNs_per_m: 6.98
    mu_static: 0.30
    mu_kinetic: 0.25
    stribeck_exponent: 1
    stribeck_velocity_mm_per_s: 1
  centre_plate:
    stiffness_MN_per_m: 135
    damping_kNs_per_m: 340
    mu_static: 0.20
    mu_kinetic: 0.17
    stribeck_exponent: 1
    stribeck_velocity_mm_per_s: 0
  side_bearing:
    stiffness_MN_per_m: 300
    damping_kNs_per_m: 900
    mu_static: 0.30
    mu_kinetic: 0.25
    stribeck_exponent: 1
    stribeck_velocity_mm_per_s: 0
  adapter:
    stiffness_MN_per_m: 100
    damping_kNs_per_m: 30
    mu_static: 0.36
    mu_kinetic: 0.30
    stribeck_exponent: 1
    stribeck_velocity_mm_per_s: 0

stick:                                 # ASSUMPTION (docs/vehicle.md, "Friction")
  stiffness_ratio: 0.837               # kt = 2(1-nu)/(2-nu) Kc (Mindlin, steel nu = 0.28)
  damping_ratio: 0.837                 # ct = same ratio x Cc

centre_plate:
  diameter_m: 0.356                    # SPEC 2.4 (14 in, assumption of SPEC)
  height_m: 0.820                      # ASSUMPTION: bowl seat height above top of rail
  seat_points: 8                       # SPEC 2.4: at least four; 8 on the rim
  stiffness_basis: plate               # Table 2.3 Kc, Cc for the whole plate (Kc/N per
                                       # point); "point": Kc, Cc per seat point
  stick_torsional_stiffness_kNm_per_rad: 28640  # plate yaw stiffness while it sticks: a
                                       # regularization, converged range (docs/vehicle.md)
  rim_depth_m: 0.02                    # ASSUMPTION: rim contact 20 mm below the seat

side_bearing:
  lateral_m: 0.635                     # SPEC 2.4 (assumption of SPEC, 50 in spacing)
  gap_mm: 4.0                          # SPEC 2.4

adapter:
  clearance_longitudinal_mm: 3.0       # SPEC 2.5
  clearance_lateral_mm: 3.0            # SPEC 2.5
  height_above_axle_m: 0.12            # ASSUMPTION: pedestal roof 0.12 m above axle centre
  pad_length_m: 0.15                   # ASSUMPTION: adapter crown pad 150 x 100 mm
  pad_width_m: 0.10
  stiffness_basis: point               # Table 2.3 Kc, Cc on each of the 4 crown-pad points;
                                       # "pair": shared by them (docs/vehicle_validation.md 6.7)
  stick_stiffness_MN_per_m: null       # stick (tangential) stiffness of an adapter's 4 crown
                                       # points together; null: stick.stiffness_ratio x Kc per point
