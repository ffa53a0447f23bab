# Configuration 3 (paper Fig. 6): a 30 cm rope in a two-peg hook: two slots
# side by side, w apart along the cable (bilateral, v^1..v^4, t and w).
name: config3
description: "rope 30 cm, a two-peg hook (bilateral, 4 points)"
seed: 3
cable:
  length_m: 0.30
  diameter_m: 0.006
  mass_per_length_kg_per_m: 0.02
  bending_stiffness_Nm2: 2.0e-5
  axial_stiffness_N: 800
  segment_length_m: 0.015
  friction_mu: 0.1
grasp:                          # arc length of each grasp from the cable start [m]
  right_s_m: 0.0
  left_s_m: 0.30
start:                          # TCP positions in the base frame [m], above the hook
  right_tcp_m: [0.45, -0.14, 0.15]
  left_tcp_m: [0.45, 0.14, 0.15]
workspace:                      # safety box of the TCPs and of everything in the cell [m]
  min_m: [0.15, -0.45, 0.0]
  max_m: [0.70, 0.45, 0.45]
limits:
  desired_tension_N: 2.0        # f_d held by the primitives
  max_tension_N: 6.0            # a primitive stops above this
pull:                           # scripted motion that pulls the cable taut (tests, benchmarks, demo)
  drop_m: 0.12                   # lower both grippers by this over 2 s
  push_m: 0.03                   # then move both +x by this over 2 s, holding f_d on each span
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
  # The two slots side by side on one line along the DLO (slot_yaw 90 deg), so
  # the DLO lies in both and meets the front (back) posts of both at once:
  # the paper's two-peg case. Each slot is 24 mm wide: the two-peg manoeuvre
  # turns the DLO by theta_d (20 deg), which moves it across the slot it
  # leaves by 11 to 20 mm, and the slot must take that without the far post
  # (24 mm less the 6 mm DLO leaves 18 mm). With the 12 mm slot of
  # configuration 2 the DLO meets the far post: two pegs again (README).
  - {type: hook, name: hook1, position_m: [0.45, 0.0], radius_m: 0.005, height_m: 0.06, posts: 4, gap_m: 0.024, width_m: 0.06, slot_yaw_deg: 90}
expected:
  - {obstacle: hook1, class: B, points: 4}
