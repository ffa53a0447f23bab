#pragma once

namespace capstan::engine {

/// Parameters of the contact estimators and of their convergence and jump
/// tests, with the defaults of the paper's Fig. 6. Loaded from the
/// `estimator:` section of the params YAML. SI inside.
///
/// Units (our reading; the paper quotes bare numbers). Fig. 6 gives
/// T_v = 4 mm, T_p = 5 mm, T_c1 = 20 mm, T_c2 = 15 mm beside sigma = 0.05,
/// q = 1e-4 and eps = 10: we read the whole filter as tuned in millimetres
/// and newtons — z = G(f) p in N^2 mm, sigma in N^2 mm, q and eps and P's
/// eigenvalues in mm^2, T_v a bound on those eigenvalues (4 mm^2) — and
/// convert every value to SI (sigma 5e-5 N^2 m, q 1e-10 m^2, eps 1e-5 m^2,
/// T_v 4e-6 m^2). The estimate itself does not depend on this choice (scaling
/// lengths scales z, sigma, sqrt(q) and sqrt(eps) together); only the
/// convergence test does. Read in metres instead, q = 1e-4 m^2 would cap the
/// information of any direction at 1/q per step and keep P's largest
/// eigenvalue near 1e-2 m^2 even while the leader sweeps the fixture at
/// 1 rad/s, so eq. (3) would never converge, contrary to the paper.
/// The YAML keeps the paper's numbers with explicit units (sigma_N2mm, q_mm2,
/// eps_mm2, T_v_mm2, T_p_mm, ...).
struct EstimatorParams {
  double sigma_N2m = 0.05e-3;  ///< measurement noise std of z = G p, R = sigma^2 I [N^2 m].
  double q_m2 = 1e-4 * 1e-6;   ///< process noise added to P per step, P^- = P + q I [m^2].
  double eps_m2 = 10.0 * 1e-6; ///< initial covariance P(0) = eps I [m^2].
  double T_v_m2 = 4.0 * 1e-6;  ///< converged when every eigenvalue of P is below T_v [m^2].
  /// R = sigma^2 I for eq. (3), one force [N^2 m]. Not in the paper: with its
  /// sigma a single force integrates the sensor noise as information along
  /// its own line (10 mN of noise put the fixture 0.29 m off); the noise of
  /// z = G(f) p is about |f| L sigma_f (2 N, 0.3 m, 10 mN: ~6e-3 N^2 m), and
  /// 5e-2 keeps eq. (3) within a millimetre over a +-60 deg sweep.
  double sigma_one_force_N2m = 0.05;
  int T_n = 30;                ///< consecutive good steps before the estimate is accepted [steps].
  double T_p_m = 0.005;        ///< minimum distance of p_hat from the TCP midpoint [m].
  double T_c1_m = 0.020;       ///< jump of the converged estimate that means a new contact [m].
  double T_c2_m = 0.015;       ///< jump within W of the first estimate that means two pegs [m].
  double W_s = 3.0;            ///< window after the first estimate for the two-peg test [s].
  /// Ours (README "The pipeline", "A point holds as the DLO wraps it"): once
  /// p_i has converged it holds while the DLO bends at it by more than this
  /// beyond its bend at convergence. The straight spans' lines pass beside a
  /// contact the DLO wraps, the more the more it bends (configuration 2, 20
  /// mm chain: about 1 mm at 30 deg, 3 mm at 58 deg), so later lines add
  /// bias, not information. pi (180 deg) never holds: the paper's estimator.
  double hold_bend_rad = 0.20943951023931956;  // 12 deg
  /// Ours (docs/method.md "The line through the torque"): each wrist's line
  /// of eq. (3) and (5) passes through the point where the wrist's torque
  /// puts the DLO's pull (the bending moment in the fingers), not through
  /// the TCP. false: the TCP, as the paper. For the ablation table.
  bool torque_line_origin = true;
  /// Ours, stop 47 (docs/method.md "The line origin from the wrist's
  /// torque"): with torque_line_origin, the wrist's torque about the
  /// vertical places the line too (the fingers' bending in the board's
  /// plane). Off by default: on the simulated cells it moved the U
  /// estimates inwards as it should but lost runs (docs/measurements.md,
  /// stop 47); false keeps the vertical plane's alone, as stops 14 to 46.
  bool torque_line_in_plane = false;
  /// Ours, stop 48 (docs/method.md "The end hanging beyond a grasp"): a
  /// wrist's pull is the span's once the weight of the end hanging beyond
  /// its grasp is taken off (the DLO graph's hanging mass: a free end, its
  /// whole weight straight down), before eq. (5)'s line is drawn. False
  /// keeps it in the pull, as stops 14 to 47: each line then tilts down by
  /// that weight over the tension.
  bool hanging_end_off = true;
};

/// Motion parameters of the pipeline's Algorithms 1 and 3 (paper Fig. 6).
/// Loaded from the `pipeline:` section (in degrees there).
struct PipelineParams {
  double theta_max_rad = 1.0471975511965976;  ///< maximum angle spanned by C and D [rad] (60 deg).
  double alpha_max_rad = 0.0872664625997165;  ///< follower-span force direction change [rad] (5 deg).
  double theta_d_rad = 0.3490658503988659;    ///< two-peg recovery rotation [rad] (20 deg).
  // Our reading of what the paper leaves open (README "The pipeline"):
  double tension_N = 2.0;            ///< f_d held by every primitive of the pipeline [N].
  double search_height_m = 0.03;     ///< TCP height the DLO is lowered to, to meet pegs [m].
  double sweep_distance_m = 0.10;    ///< forward (+x) reach of the back-and-forth search [m].
  double sweep_speed_m_s = 0.01;     ///< speed of the search [m/s].
  double contact_angle_rad = 0.0698; ///< a wrist force this far off the gripper line means a contact [rad] (4 deg).
  double fixture_check_m = 0.10;     ///< how far B moves each arm to look for a fixture [m].
  double extra_force_N = 0.5;        ///< extra force that reveals a fixture [N].
  double fixture_guess_m = 0.30;     ///< initial distance of a fixture along its span [m].
  double circle_speed_rad_s = 0.2;   ///< angular speed of C and D [rad/s].
  /// How the arms move once a unilateral or bilateral contact converged
  /// (README "The pipeline" measures both):
  /// kSearch (ours, the default): the back-and-forth search of A goes on and
  /// meets the next contact itself;
  /// kRoute: Algorithm 3 about every contact (lines 2-4 and 14-22): E and B
  /// towards p_i, C around p_i up to theta_max, back to the recovery pose.
  enum class Motion { kSearch, kRoute };
  Motion motion = Motion::kSearch;
  double route_approach_m = 0.05;    ///< how far B brings the leader towards p_i before C [m].
  // Tuned on the five paper configurations (ours; docs/method.md says why each):
  /// The left wrist's force turning this far from the accepted contact means
  /// a new contact between them (5x the angle 10 mN of noise makes at 2 N) [rad].
  double new_contact_angle_rad = 0.026;
  /// The smallest angle at which a chained contact's two lines of eq. (5)
  /// may cross (along the near line the length constraint magnifies a length
  /// error by 1 / (1 - cos angle): 17x at 20 deg) [rad].
  double chain_min_crossing_rad = 0.35;
  /// How far the near wrist's lines must have turned about a chained contact
  /// before their crossing says where along the near line it lies [rad].
  double triangulation_spread_rad = 0.175;
  /// A search leg (or route's C) turns back when a wrist's force reaches this
  /// fraction of the safety tension limit (configuration 1 peaks at 0.72) [-].
  double turn_back_fraction = 0.85;
  /// Active sensing (ours, ProbeBehaviour): a leg that ends with a chained
  /// contact in hand and its estimate not converged first turns the near
  /// span about where the contact would be by this much (C on the near arm),
  /// twice triangulation_spread so the near lines turn far enough to cross;
  /// 0: no probe, the leg ends what it found [rad].
  double probe_turn_rad = 0.35;
  /// Each probe turn estimates the chained contact from its own near lines
  /// (ours): the lines from before the turn, and the filter fed by them,
  /// start over as it starts (ContactTracker::restartNearLines).
  bool probe_fresh_lines = true;
  /// A probe turn whose gripper has not gone on round its circle by half a
  /// degree for this long stops there, as a turn made in full (ours: the
  /// arm at the end of its reach, or its joints at their limits, does not
  /// follow C's command and the turn would wait for the time budget) [s];
  /// 0: a turn ends only on its angle, the tension or the span test.
  double probe_stall_s = 2.0;
  /// The tracker updates a contact's estimate only while both wrists pull
  /// over half f_d (bothTaut; the one-sensor baseline: its left wrist), as
  /// it detects contacts (ours): a slack span's line says where the DLO
  /// sags, not where it bends.
  bool estimate_when_taut = true;
  /// The wrists' drift across the gripper line is taken off while the DLO
  /// hangs free and taut before the first contact, with this time constant
  /// (ours, WristDrift) [s]; 0: the tare at the start stands.
  double drift_tau_s = 5.0;
  /// The most WristDrift takes off a wrist in all since the tare [N].
  double drift_max_N = 0.02;
  /// How long the peg left by the two-peg manoeuvre is refined after it
  /// converged before the arms move on [s].
  double two_peg_refine_s = 1.0;
  /// How far the two-peg manoeuvre circles p_i with the arm whose span it
  /// turns off the pegs (backwards on a leg that met them forwards, forwards
  /// on one that met them backwards); the other arm circles theta_d.
  /// Ours: theta_d on both swung a hook's span onto the slot's far post
  /// [rad] (10 deg).
  double two_peg_leave_rad = 0.17453292519943295;
  /// The two-peg manoeuvre skips its first hold when a C before it stopped
  /// near the tension limit (its span pressed on a contact the test had not
  /// seen; ours).
  bool two_peg_skip_pressed = true;
  /// The two-peg manoeuvre's first hold does not fix its point when it lies
  /// more than T_c1 / 2 from where the pressing span's lines crossed as its
  /// C turned them by more than triangulation_spread (the DLO leans on two
  /// contacts; ours).
  bool two_peg_hold_check = true;
  /// How far an outward search leg goes on past sweep_distance when, as it
  /// ends, a span's line has turned off every contact it could run to by
  /// more than new_contact_angle: a contact met in the leg's last mm (ours;
  /// the leg goes on once) [m]; 0: the legs end at sweep_distance.
  double leg_extension_m = 0.015;
  /// A search leg that turns back at the tension limit with no contact in
  /// hand and the DLO straight backs off and runs on again instead, once
  /// per leg (ours: the DLO stuck on a contact before it bent on it).
  bool turn_back_retry = true;
  /// Each search leg the sweep steps on to starts with its turn-back
  /// disarmed: it turns back on the tension only once the pull has fallen
  /// under the re-arm level on it, or has risen halfway from the turn-back
  /// level to the limit (ours: a reversed leg starts with the last leg's
  /// pull, which falls as the DLO unwraps).
  bool turn_back_rearm_per_leg = true;
  /// Once a fixture is estimated the leader's wrist is re-zeroed again for
  /// the end that hung slack from it to the fixture as the wrists were
  /// re-zeroed (taken then for a free end hanging down), and the estimate
  /// moved with it (ours: FixtureBehaviour).
  bool fixture_slack_tare = true;
  /// The fixture's line of eq. (3) starts where the DLO's straight part
  /// passes the leader's TCP: the DLO leaves the fingers along their axis
  /// (the gripper line at the re-zeroing, turned with the TCP since) and
  /// bends towards the fixture over sqrt(EI / T), the bend in the vertical
  /// plane through the pull taken (ours, stop 49: verticalFingerBendShift;
  /// docs/method.md "The fixture's line leaves the fingers' bend"). False:
  /// through the TCP, as stops 29 to 48.
  bool fixture_finger_bend = true;
  /// A forward and a backward contact this close in the horizontal plane are
  /// the two sides of one slot (bilateral) [m].
  double slot_pairing_m = 0.05;
  /// Ticks both wrists must line up again before a contact counts as released.
  int release_ticks = 50;
  /// A DLO hanging slack this long in a search leg (both wrists under half
  /// f_d) has left its contacts: released as if lined up again [s]; 0: never.
  double slack_release_s = 1.0;
  /// Route: B never brings the leader nearer p_i than this (C needs a radius) [m].
  double route_min_radius_m = 0.06;
  /// Algorithm 1: the slack test waits this long after D starts [s], and
  /// low-passes the follower's force over this time constant [s].
  double fixture_settle_s = 0.5;
  double fixture_filter_s = 0.05;
  /// The wrists are re-zeroed on the straight DLO after A took up the slack,
  /// from their mean over this long [s]; 0: left as calibrated (WristTare).
  double tare_s = 0.4;
  /// A chained contact's estimate is accepted only moving slower than this
  /// over the monitor's T_n good steps [m/s] (ContactTracker).
  double chain_max_drift_m_s = 0.005;
  /// The run's time budget from the pipeline's start [s]; 0: none. With
  /// kBudgetMargin_s of it left the pipeline ends where it is, fixes the
  /// contact in hand if it converged, and classifies what it has (Pipeline).
  double time_budget_s = 0.0;
};

}  // namespace capstan::engine
