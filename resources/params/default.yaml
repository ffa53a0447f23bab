# Capstan default parameters (paper Fig. 6). SI units; angles in degrees.
# Every field is required: a missing, unknown or out-of-range field is an error.

model:                              # the DLO path graph (paper Section III)
  mass_per_length_kg_per_m: 0.02    # rho, DLO mass per length [kg/m]
  sag_threshold_m: 0.005            # s_bar: above it the span must be tensioned more [m]
  taut_tension_N: 0.3               # a span below this tension is not taut [N]
  friction_mu: 0.1                  # DLO-peg friction, for the capstan ratio [-]
  elasticity_forgetting: 0.995      # forgetting factor of the f-over-d elasticity fit
  gravity_m_per_s2: 9.81
  bending_stiffness_Nm2: 2.0e-5     # EI of the DLO [N m^2], 0 to 0.01 (ours): eq. (5)'s lines move by
                                    # the elastica's offset at the contact; 0 = the paper's straight spans

estimator:                          # Kalman contact estimators (paper Section IV, Fig. 6)
  # The paper's numbers in its units (mm, N); converted to SI on load.
  sigma_N2mm: 0.05                  # R = sigma^2 I on z = G(f) p [N^2 mm]
  q_mm2: 1.0e-4                     # process noise added to P per step [mm^2]
  eps_mm2: 10.0                     # P(0) = eps I [mm^2]
  T_v_mm2: 4.0                      # converged when every eigenvalue of P < T_v [mm^2]
  sigma_one_force_N2mm: 50.0        # R for eq. (3), one force (ours: see README) [N^2 mm]
  T_n: 30                           # consecutive good steps to accept
  T_p_mm: 5.0                       # minimum distance from the TCP midpoint [mm]
  T_c1_mm: 20.0                     # jump after convergence => new contact [mm]
  T_c2_mm: 15.0                     # jump within W => two pegs at once [mm]
  W_s: 3.0                          # two-peg window [s]
  hold_bend_deg: 12.0               # ours: a converged p_i holds once the DLO bends at it this much
                                    # more than at convergence (its lines pass beside a wrapped
                                    # contact); 180 never holds, as the paper (README)
  torque_line_origin: true          # ours: each wrist's line passes where its torque puts the pull
                                    # (false: through the TCP, as the paper)
  torque_line_in_plane: false       # ours: true takes its torque about the vertical too (the
                                    # fingers' bending in the board's plane); off: it lost runs
                                    # on the simulated cells (docs/measurements.md, stop 47)
  hanging_end_off: true             # ours: each wrist's pull is the span's once the weight of the
                                    # end hanging beyond its grasp is taken off (false: kept in it)

pipeline:                           # motions of Algorithms 1 and 3 (Fig. 6)
  theta_max_deg: 60
  alpha_max_deg: 5
  theta_d_deg: 20
  # Our reading where the paper is silent (README "The pipeline"):
  tension_N: 2.0                    # f_d held by every primitive of the pipeline [N]
  search_height_m: 0.03             # TCP height the DLO is lowered to, to meet pegs [m]
  sweep_distance_m: 0.10            # forward reach of the back-and-forth search [m]
  sweep_speed_m_s: 0.006            # speed of the search [m/s]
  contact_angle_deg: 4.0            # a wrist force this far off the gripper line means a contact
  fixture_check_m: 0.15             # how far B moves each arm looking for a fixture [m]
  extra_force_N: 0.5                # extra force on the mover that reveals a fixture [N]
  fixture_guess_m: 0.30             # initial distance of a fixture along its span [m]
  circle_speed_rad_s: 0.2           # angular speed of primitives C and D [rad/s]
  motion: search                    # after a contact converged: search (A goes on) or route (Algorithm 3:
                                    # E, B towards p_i, C around it, back to the recovery pose)
  route_approach_m: 0.05            # route: how far B brings the leader towards p_i before C [m]
  # Tuned on the five paper configurations (ours; docs/method.md "Tuned numbers"):
  new_contact_angle_deg: 1.4896902673401402   # the left wrist's force this far off the accepted
                                    # contact is a new contact (0.026 rad: 5x what 10 mN of noise turns at 2 N)
  chain_min_crossing_deg: 20.05352282957881   # a chained contact's lines of eq. (5) must cross at
                                    # least this much (0.35 rad; the length error grows 1/(1-cos));
                                    # only where the length's point is the estimate (--motion route,
                                    # --estimator two-sensor-length): the default waits for the crossing
  triangulation_spread_deg: 10.026761414789405  # near lines turned this far: their crossing places
                                    # the chained contact along the near line (0.175 rad)
  turn_back_fraction: 0.85          # a search leg / route's C turns back at this fraction of the
                                    # tension limit (configuration 1 peaks at 0.72) [-]
  probe_turn_deg: 20.05352282957881  # a leg ending on an unestimated chained contact first turns the
                                    # near span this far about it (2x triangulation_spread; 0: no probe)
  probe_fresh_lines: true           # each probe turn estimates the contact from its own near lines only
  estimate_when_taut: true          # a contact's estimate is updated only while both wrists pull over half f_d
  drift_tau_s: 5.0                  # the wrists' drift across the gripper line is taken off with this time constant while the DLO hangs free before the first contact [s] (0: never)
  drift_max_N: 0.02                 # and at most this much in all per wrist [N]
  probe_stall_s: 2.0                # a probe turn whose gripper has not gone on 0.5 deg round its circle this long stops there [s] (0: never)
  two_peg_refine_s: 1.0             # the peg left by the two-peg manoeuvre is refined this long [s]
  two_peg_skip_pressed: true        # the two-peg manoeuvre's first hold is skipped after a C stopped near the tension limit
  two_peg_hold_check: true          # the first hold's point is dropped if over T_c1/2 from the pressing span's lines' crossing
  two_peg_leave_deg: 10.0           # the span the two-peg manoeuvre turns off the pegs circles this far, the other theta_d [deg]
  leg_extension_m: 0.015            # an outward leg ending as a span turns off its known contacts goes on this far, once [m] (0: never)
  turn_back_retry: true             # a leg turning back on the tension with the DLO straight and no contact in hand backs off 10 mm and runs on again, once
  turn_back_rearm_per_leg: true     # each next search leg turns back on the tension only once the pull fell under the re-arm level on it (or rose halfway to the limit)
  fixture_slack_tare: true          # once the fixture converges, its end's slack hang at the tare is re-zeroed off the leader's wrist, the estimate moved
  fixture_finger_bend: true         # ours: the fixture's line starts where the DLO clamped along the leader's fingers runs straight, 2 sqrt(EI/T) sin(psi/2) off the TCP, its bend in the pull's vertical plane (false: through the TCP)
  slot_pairing_m: 0.05              # forward and backward contacts this close are one slot (B) [m]
  release_ticks: 50                 # ticks both wrists line up again before a contact is released
  slack_release_s: 1.0              # a DLO slack this long in a search leg has left its contacts [s]
                                    # (5x release_ticks; 0: never; docs/method.md)
  route_min_radius_m: 0.06          # route: B stops this far from p_i (C needs a radius) [m]
  fixture_settle_s: 0.5             # Algorithm 1: the slack test waits this long after D starts [s]
  fixture_filter_s: 0.05            # and low-passes the follower's force over this [s]
  tare_s: 0.4                       # after A, the wrists are re-zeroed on the straight DLO from their
                                    # mean over this long [s] (0: left as calibrated; docs/method.md)
  chain_max_drift_mm_s: 5.0         # a chained estimate is accepted only moving slower than this over
                                    # T_n steps [mm/s] (seen: 17 mm/s creeping, 2-3 mm/s of noise)
  time_budget_s: 150.0              # the run's time budget from the pipeline's start [s] (0: none): with
                                    # 1 s left the pipeline ends where it is and classifies what it has
                                    # (the evaluation stops a run at 150 s)

controller:                         # hybrid force-position control (paper eq. 8-11)
  k_p_per_s: 4.0                    # position gain k_p [1/s]
  k_o_per_s: 4.0                    # orientation gain k_o [1/s]
  k_f_m_per_Ns: 0.0                 # force gain k_f [m/(N s)]; 0 = bandwidth / estimated elasticity
  k_f_default_m_per_Ns: 0.01        # k_f until an elasticity is estimated
  k_f_bandwidth_per_s: 20.0         # force-loop bandwidth when k_f comes from the elasticity [1/s]
  max_tcp_speed_m_s: 0.10           # TCP speed limit; faster commands are scaled down
  max_tcp_rate_rad_s: 0.8           # TCP angular rate limit

ik:                                 # differential inverse kinematics
  damping: 0.02                     # maximum damped-least-squares lambda (near singularities)
  singular_threshold: 0.05          # smallest singular value below which damping grows
  limit_margin_rad: 0.05            # joints are held this far from their limits [rad]
  nullspace_gain: 0.5               # pull of the redundancy towards mid-range [1/s]
