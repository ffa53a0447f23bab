# Configuration 1 (paper Fig. 6): a 30 cm rope routed around two unilateral pegs.
name: config1
description: "rope 30 cm, two unilateral pegs"
seed: 1
cable:
  length_m: 0.30
  diameter_m: 0.004
  mass_per_length_kg_per_m: 0.02
  bending_stiffness_Nm2: 2.0e-5
  axial_stiffness_N: 800
  segment_length_m: 0.015
  friction_mu: 0.1
grasp:                          # arc length of each grasp from the cable start [m]
  right_s_m: 0.0
  left_s_m: 0.30
start:                          # TCP positions in the base frame [m], above the pegs
  right_tcp_m: [0.40, -0.14, 0.15]
  left_tcp_m: [0.40, 0.14, 0.15]
workspace:                      # safety box of the TCPs and of everything in the cell [m]
  min_m: [0.15, -0.45, 0.0]
  max_m: [0.70, 0.45, 0.45]
limits:
  desired_tension_N: 2.0        # f_d held by the primitives
  max_tension_N: 6.0            # a primitive stops above this
pull:                           # scripted motion that pulls the cable taut (tests, benchmarks, demo)
  drop_m: 0.12                   # lower both grippers by this over 2 s
  push_m: 0.10                   # then move both +x by this over 2 s, holding f_d on each span
sensor:                         # ATI Mini20-like wrist sensors
  rate_hz: 1000
  force_noise_N: 0.01
  torque_noise_Nm: 0.0005
  force_bias_N: [0.05, -0.03, 0.02]
  torque_bias_Nm: [0.001, 0.0, -0.001]
  tool_mass_kg: 0.25
  tool_com_m: [0.0, 0.0, 0.05]
sim:
  physics_hz: 1000
  control_hz: 250
  solver: exact
  iterations: 30
  inertia_scale: 10
obstacles:
  - {type: peg, name: peg1, position_m: [0.44, -0.05], radius_m: 0.005, height_m: 0.06}
  - {type: peg, name: peg2, position_m: [0.46, 0.05], radius_m: 0.005, height_m: 0.06}
expected:
  - {obstacle: peg1, class: U, points: 1}
  - {obstacle: peg2, class: U, points: 1}
