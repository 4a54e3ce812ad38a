/**
 * @file param_table.h
 * @brief The parameter table of the flight software, once: every tunable number of fsw_config_t.
 *
 * FSW_PARAMS(X) expands X(id, "name", field, default, "unit", min, max, "source") for every
 * parameter, one per line:
 *   id      the stable upload id (SIL_FSW_PARAMS over LCM, `--fsw-set`); never reused nor renumbered,
 *           new parameters are appended with the next id;
 *   name    the stable dotted name (harness `--fsw-set NAME=VALUE`, `--fsw-keys`);
 *   field   the double of fsw_config_t it sets (the name stays when a field moves: e.g. id 23
 *           "braking_end_speed_mps" is braking.gate_speed_mps since issue 11);
 *   default the mission value (fsw_config_default() is generated from this column);
 *   unit    SI unit ("-" for dimensionless);
 *   min,max the accepted range (plausibility: wide enough for every study the tools run, tight
 *           enough to stop a typo such as a thrust in kN); fsw_param_set() and fsw_config_validate()
 *           both refuse a value outside it;
 *   source  "brief" = ../shared/docs/brief.md (2014 CUMCM problem A and the Chang'e-3 facts it
 *           cites), "optimum" = the fuel optimum of tools/optimal (docs/optimal.md), "design" = a
 *           choice of this project, with the reason.
 * fsw_config_validate() adds the relations between parameters (orderings, sums) to the ranges.
 * The vehicle and Moon values must equal the default scenario's (sil/scenarios/default.toml).
 *
 * Meaning changes of ids (issue 11): ids 28, 29, 36, 37, 38 ("fast_law.speed_limit_mps",
 * "fast_law.tilt_max_deg", "fast_law.arrive_vel_mps", "fast_law.thrust_lo_margin",
 * "fast_law.thrust_hi_margin") are now the fast adjustment's quintic fallback only; the nulling
 * law's own values are ids 95-100 ("fast_adjustment.*", same defaults). Ids 101-103 are new.
 */
#ifndef FSW_PARAM_TABLE_H
#define FSW_PARAM_TABLE_H

/* clang-format off */
/* MISRA C:2012 rule 20.7 (macro parameters in parentheses) cannot hold for an X-macro: X names the
 * macro to apply; an accepted deviation (MISRA_ACCEPTED in mk/reliability.mk, docs/reliability.md). */
#define FSW_PARAMS(X) \
    X(0, "dt_s", dt_s, (0.02), "s", 0.001, 1.0, "design: 50 Hz, see fsw.h") \
    X(1, "moon_gm_m3ps2", moon_gm_m3ps2, (4.9028e12), "m^3/s^2", 4000000000000.0, 6000000000000.0, "brief: GM; the problem's 7.3477e22 kg would give 4.904e12") \
    X(2, "moon_radius_m", moon_radius_m, (1737013.0), "m", 1700000.0, 1800000.0, "brief: mean radius 1737.013 km") \
    X(3, "site_elevation_m", site_elevation_m, (-2641.0), "m", -10000.0, 12000.0, "brief: site elevation") \
    X(4, "mass0_kg", mass0_kg, (2400.0), "kg", 500.0, 5000.0, "brief: mass at the start of powered descent") \
    X(5, "exhaust_vel_mps", exhaust_vel_mps, (2940.0), "m/s", 1000.0, 5000.0, "brief: effective exhaust velocity") \
    X(6, "thrust_min_N", thrust_min_N, (1500.0), "N", 0.0, 20000.0, "brief") \
    X(7, "thrust_max_N", thrust_max_N, (7500.0), "N", 100.0, 20000.0, "brief") \
    X(8, "slew_rate_dps", slew_rate_dps, (10.0), "deg/s", 0.1, 90.0, "design: attitude-control rate limit; equals the plant's default") \
    X(9, "slew_margin", slew_margin, (0.6), "-", 0.05, 1.0, "design: plans leave 40 % of the rate for corrections") \
    X(10, "nav_timeout_s", nav_timeout_s, (1.0), "s", 0.02, 60.0, "design: 50 steps without nav -> navigation lost") \
    X(11, "nav_radius_min_m", nav_radius_min_m, (1737013.0 - 20000.0), "m", 1000000.0, 2000000.0, "design: below the deepest lunar terrain") \
    X(12, "nav_radius_max_m", nav_radius_max_m, (1737013.0 + 200000.0), "m", 1000000.0, 3000000.0, "design: above the 100 km apolune") \
    X(13, "nav_speed_max_mps", nav_speed_max_mps, (2500.0), "m/s", 1.0, 10000.0, "design: above lunar escape speed (2.38 km/s)") \
    X(14, "alt_valid_max_m", alt_valid_max_m, (30000.0), "m", 10.0, 200000.0, "design: altimeter sanity limit") \
    X(15, "braking.thrust_N", braking.thrust_N, (7500.0), "N", 100.0, 20000.0, "brief: full thrust (fuel-optimal at constant F)") \
    X(16, "braking.loop_omega_radps", braking.loop_omega_radps, (0.05), "rad/s", 0.0, 1.0, "design: 20 s altitude loop, well inside the 414 s burn") \
    X(17, "braking.loop_zeta", braking.loop_zeta, (1.0), "-", 0.0, 5.0, "design: critically damped") \
    X(18, "braking.dpitch_max_deg", braking.dpitch_max_deg, (20.0), "deg", 0.0, 90.0, "design: correction authority") \
    X(19, "braking.min_hspeed_mps", braking.min_hspeed_mps, (0.5), "m/s", 0.0, 100.0, "design") \
    X(20, "braking.terminal_speed_mps", braking.terminal_speed_mps, (250.0), "m/s", 0.0, 2000.0, "design: last ~35 s of the burn target the gate") \
    X(21, "braking.terminal_tgo_min_s", braking.terminal_tgo_min_s, (3.0), "s", 0.0, 100.0, "design") \
    X(22, "braking_end_alt_m", braking_end_alt_m, (3000.0), "m", 100.0, 15000.0, "brief: main braking ends at 3 km") \
    X(23, "braking_end_speed_mps", braking.gate_speed_mps, (57.0), "m/s", 0.0, 500.0, "brief: speed 57 m/s at 3 km (the phase gate and the braking law's gate speed)") \
    X(24, "fast_end_alt_m", fast_end_alt_m, (2400.0), "m", 100.0, 10000.0, "brief: fast adjustment ends at 2.4 km") \
    X(25, "fast_end_vz_mps", fast_end_vz_mps, (-30.0), "m/s", -100.0, 0.0, "design: the fallback (quintic) brakes the descent to this") \
    X(26, "fast_end_margin_m", fast_adjustment.end_margin_m, (40.0), "m", 0.0, 500.0, "design: vertical ~0.8 s above the gate (prediction error: < 10 m); 25 m left the axis 1.8 deg short of vertical at 2.4 km over craters with the targeting (issue 13)") \
    X(27, "fast_slew_fraction", fast_adjustment.slew_fraction, (0.9), "-", 0.05, 1.0, "design: the optimum turns at the full slew rate; 10 % spare") \
    X(28, "fast_law.speed_limit_mps", fast_law.speed_limit_mps, (65.0), "m/s", 0.1, 500.0, "design (fallback): |vz| <= 65 m/s at 2.4 km (optimum: 51)") \
    X(29, "fast_law.tilt_max_deg", fast_law.tilt_max_deg, (80.0), "deg", 0.0, 90.0, "design") \
    X(30, "fast_law.tgo_min_s", fast_law.tgo_min_s, (5.0), "s", 0.1, 1000.0, "design: time-to-go scan range") \
    X(31, "fast_law.tgo_max_s", fast_law.tgo_max_s, (200.0), "s", 0.1, 5000.0, "design: time-to-go scan range") \
    X(32, "fast_law.research_period_s", fast_law.research_period_s, (1e9), "s", 0.02, 1000000000.0, "design: T chosen once per target, then counted down (as Apollo)") \
    X(33, "fast_law.tgo_freeze_s", fast_law.tgo_freeze_s, (3.0), "s", 0.0, 100.0, "design: the plan's end is stiff; keep T counting down there") \
    X(34, "fast_law.tgo_floor_s", fast_law.tgo_floor_s, (2.0), "s", 0.02, 100.0, "design: rate targeting only (no position loop): a short floor is stable") \
    X(35, "fast_law.arrive_pos_m", fast_law.arrive_pos_m, (0.3), "m", 0.0, 100.0, "design: arrival tolerance (inside every gate's)") \
    X(36, "fast_law.arrive_vel_mps", fast_law.arrive_vel_mps, (0.05), "m/s", 0.0, 10.0, "design") \
    X(37, "fast_law.thrust_lo_margin", fast_law.thrust_lo_margin, (0.0), "-", 0.0, 0.9, "optimum: rotate and fall at the engine minimum") \
    X(38, "fast_law.thrust_hi_margin", fast_law.thrust_hi_margin, (0.0), "-", 0.0, 0.9, "optimum: null the horizontal speed at full thrust") \
    X(39, "hover_alt_m", hover_alt_m, (100.0), "m", 10.0, 1000.0, "brief: hover 100 m above the chosen site") \
    X(40, "coarse_max_offset_m", imaging.coarse_max_offset_m, (1100.0), "m", 0.0, 5000.0, "design: inside the 2300 m image (half-width 1150 m)") \
    X(41, "coarse_site_timeout_s", imaging.coarse_site_timeout_s, (10.0), "s", 0.0, 600.0, "design: then descend over the image centre") \
    X(42, "coarse_law.speed_limit_mps", coarse_law.speed_limit_mps, (80.0), "m/s", 0.1, 500.0, "design: above the optimum's 69 m/s (the published solution: 60)") \
    X(43, "coarse_law.tilt_max_deg", coarse_law.tilt_max_deg, (45.0), "deg", 0.0, 90.0, "design") \
    X(44, "coarse_law.tgo_min_s", coarse_law.tgo_min_s, (10.0), "s", 0.1, 1000.0, "design: time-to-go scan range") \
    X(45, "coarse_law.tgo_max_s", coarse_law.tgo_max_s, (400.0), "s", 0.1, 5000.0, "design: time-to-go scan range") \
    X(46, "coarse_law.research_period_s", coarse_law.research_period_s, (1e9), "s", 0.02, 1000000000.0, "design: T chosen once per target, then counted down (as Apollo)") \
    X(47, "coarse_law.tgo_freeze_s", coarse_law.tgo_freeze_s, (3.0), "s", 0.0, 100.0, "design: the plan's end is stiff; keep T counting down there") \
    X(48, "coarse_law.tgo_floor_s", coarse_law.tgo_floor_s, (5.0), "s", 0.02, 100.0, "design: closed-loop bandwidth 2.6/T = 0.5 rad/s at most, slow enough for the 10 deg/s axis") \
    X(49, "coarse_law.arrive_pos_m", coarse_law.arrive_pos_m, (0.5), "m", 0.0, 100.0, "design: the hover (10 s) absorbs the rest; gate 2 m") \
    X(50, "coarse_law.arrive_vel_mps", coarse_law.arrive_vel_mps, (0.07), "m/s", 0.0, 10.0, "design: hover gate 0.2 m/s on the sum of three axes") \
    X(51, "coarse_law.thrust_lo_margin", coarse_law.thrust_lo_margin, (0.0), "-", 0.0, 0.9, "optimum: coast at the engine minimum") \
    X(52, "coarse_law.thrust_hi_margin", coarse_law.thrust_hi_margin, (0.10), "-", 0.0, 0.9, "design: 10 % below the 7500 N maximum for corrections") \
    X(53, "hover_time_s", hover_time_s, (10.0), "s", 0.0, 600.0, "design: hover while the 0.1 m map is taken and scored") \
    X(54, "hold_horizon_s", hold_horizon_s, (8.0), "s", 0.1, 100.0, "design: station-keeping horizon") \
    X(55, "fine_max_offset_m", imaging.fine_max_offset_m, (45.0), "m", 0.0, 500.0, "design: inside the 100 m image (half-width 50 m)") \
    X(56, "fine_site_timeout_s", imaging.fine_site_timeout_s, (20.0), "s", 0.0, 600.0, "design: then descend straight down") \
    X(57, "fine_end_alt_m", fine_end_alt_m, (30.0), "m", 1.0, 500.0, "brief: fine avoidance ends 30 m above the site") \
    X(58, "fine_end_vz_mps", fine_end_vz_mps, (-10.0), "m/s", -30.0, 0.0, "design: fly through 30 m (brief: horizontal 0 only); optimum 8.3 m/s") \
    X(59, "fine_law.speed_limit_mps", fine_law.speed_limit_mps, (5.0), "m/s", 0.1, 500.0, "design: 5 m/s (optimum 9, published 3): at 10 m/s 2.7 % of dispersed crater landings touched down hard; at 5 m/s none, for +1.9 kg") \
    X(60, "fine_law.tilt_max_deg", fine_law.tilt_max_deg, (20.0), "deg", 0.0, 90.0, "design") \
    X(61, "fine_law.tgo_min_s", fine_law.tgo_min_s, (3.0), "s", 0.1, 1000.0, "design: time-to-go scan range") \
    X(62, "fine_law.tgo_max_s", fine_law.tgo_max_s, (200.0), "s", 0.1, 5000.0, "design: time-to-go scan range") \
    X(63, "fine_law.research_period_s", fine_law.research_period_s, (1e9), "s", 0.02, 1000000000.0, "design: T chosen once per target, then counted down (as Apollo)") \
    X(64, "fine_law.tgo_freeze_s", fine_law.tgo_freeze_s, (3.0), "s", 0.0, 100.0, "design: the plan's end is stiff; keep T counting down there") \
    X(65, "fine_law.tgo_floor_s", fine_law.tgo_floor_s, (3.0), "s", 0.02, 100.0, "design: 2.6/T = 0.87 rad/s; at 5 s the divert was still 0.11 m/s at 30 m in 2 of 40 crater runs (issue 13 s4)") \
    X(66, "fine_law.arrive_pos_m", fine_law.arrive_pos_m, (0.3), "m", 0.0, 100.0, "design: arrival tolerance (inside every gate's)") \
    X(67, "fine_law.arrive_vel_mps", fine_law.arrive_vel_mps, (0.05), "m/s", 0.0, 10.0, "design") \
    X(68, "fine_law.thrust_lo_margin", fine_law.thrust_lo_margin, (0.0), "-", 0.0, 0.9, "optimum: coast at the engine minimum") \
    X(69, "fine_law.thrust_hi_margin", fine_law.thrust_hi_margin, (0.10), "-", 0.0, 0.9, "design: 10 % below the 7500 N maximum for corrections") \
    X(70, "cutoff_alt_m", cutoff_alt_m, (4.0), "m", 0.5, 50.0, "brief: speed 0 and engine cut at 4 m") \
    X(71, "slow_law.speed_limit_mps", slow_law.speed_limit_mps, (10.0), "m/s", 0.1, 500.0, "design: above the optimum's 9 m/s") \
    X(72, "slow_law.tilt_max_deg", slow_law.tilt_max_deg, (10.0), "deg", 0.0, 90.0, "design") \
    X(73, "slow_law.tgo_min_s", slow_law.tgo_min_s, (1.0), "s", 0.1, 1000.0, "design: time-to-go scan range, and the vertical floor below tgo_floor_s (min of the two): at 3 s the receding cubic (zeta 0.82) overshot 4 m and a dispersed flat landing reached the 3.5 m floor at 0.24 m/s (issue 13 s4)") \
    X(74, "slow_law.tgo_max_s", slow_law.tgo_max_s, (200.0), "s", 0.1, 5000.0, "design: time-to-go scan range") \
    X(75, "slow_law.research_period_s", slow_law.research_period_s, (1e9), "s", 0.02, 1000000000.0, "design: T chosen once per target, then counted down (as Apollo)") \
    X(76, "slow_law.tgo_freeze_s", slow_law.tgo_freeze_s, (3.0), "s", 0.0, 100.0, "design: the plan's end is stiff; keep T counting down there") \
    X(77, "slow_law.tgo_floor_s", slow_law.tgo_floor_s, (5.0), "s", 0.02, 100.0, "design: closed-loop bandwidth 2.6/T = 0.5 rad/s at most, slow enough for the 10 deg/s axis") \
    X(78, "slow_law.arrive_pos_m", slow_law.arrive_pos_m, (0.3), "m", 0.0, 100.0, "design: arrival tolerance (inside every gate's)") \
    X(79, "slow_law.arrive_vel_mps", slow_law.arrive_vel_mps, (0.1), "m/s", 0.0, 10.0, "design: gate 0.2 m/s at the cut-off") \
    X(80, "slow_law.thrust_lo_margin", slow_law.thrust_lo_margin, (0.0), "-", 0.0, 0.9, "optimum: coast at the engine minimum") \
    X(81, "slow_law.thrust_hi_margin", slow_law.thrust_hi_margin, (0.10), "-", 0.0, 0.9, "design: 10 % below the 7500 N maximum for corrections") \
    X(82, "gate_margin_m", gate_margin_m, (1.0), "m", 0.0, 50.0, "design: safety-net floors below the fine and slow targets") \
    X(83, "freefall_timeout_s", freefall_timeout_s, (5.0), "s", 0.1, 60.0, "design: 2.2 s from 4 m (brief), with margin") \
    X(84, "descent_freeze_speed_mps", descent_freeze_speed_mps, (1.0), "m/s", 0.01, 10.0, "design: the last 0.3 s of a 3.6 m/s^2 burn, where altimeter noise (0.1 m) matters") \
    X(85, "descent_speed_gain_ps", descent_speed_gain_ps, (0.5), "1/s", 0.01, 10.0, "design: 2 s time constant of the rate hold at a speed limit") \
    X(86, "descent_height_filter_s", descent_height_filter_s, (0.5), "s", 0.02, 10.0, "design: altimeter noise / 7; a 25 steps memory") \
    X(87, "descent_divert_excess", descent_divert_excess, (2.0), "-", 0.5, 100.0, "design: a demand up to twice the tilt-limited acceleration is clamped (the default divert asks 1.4x)") \
    X(88, "accel_est_tau_s", estimators.accel_tau_s, (10.0), "s", 0.1, 1000.0, "design: velocity noise 0.01 m/s -> < 1 % at 1500 N") \
    X(89, "accel_scale_limit", estimators.accel_scale_limit, (0.25), "-", 0.01, 0.9, "design: beyond a 25 % thrust or mass error, not believed") \
    X(90, "terrain_filter_s", estimators.terrain_filter_s, (20.0), "s", 0.02, 1000.0, "design: at 1.7 km/s a crater rim passes in < 1 s; the laws see the mean terrain over ~30 km") \
    X(91, "fast_law.arrive_hpos_m", fast_law.arrive_hpos_m, (0.3), "m", 0.0, 100.0, "design") \
    X(92, "coarse_law.arrive_hpos_m", coarse_law.arrive_hpos_m, (2.0), "m", 0.0, 100.0, "design: the hover re-centres over the site (fine image: 100 m)") \
    X(93, "fine_law.arrive_hpos_m", fine_law.arrive_hpos_m, (0.3), "m", 0.0, 100.0, "design") \
    X(94, "slow_law.arrive_hpos_m", slow_law.arrive_hpos_m, (0.5), "m", 0.0, 100.0, "design: touchdown within 2 m of the site") \
    X(95, "fast_adjustment.end_speed_max_mps", fast_adjustment.end_speed_max_mps, (65.0), "m/s", 0.1, 500.0, "design: |vz| <= 65 m/s at 2.4 km (optimum: 51); was fast_law.speed_limit_mps before issue 11") \
    X(96, "fast_adjustment.tilt_max_deg", fast_adjustment.tilt_max_deg, (80.0), "deg", 0.0, 89.0, "design: segment A pitch >= 10 deg; was fast_law.tilt_max_deg") \
    X(97, "fast_adjustment.pitch_max_deg", fast_adjustment.pitch_max_deg, (85.0), "deg", 1.0, 89.0, "design: a little short of vertical, where the nulling would take unboundedly long") \
    X(98, "fast_adjustment.hspeed_done_mps", fast_adjustment.hspeed_done_mps, (0.05), "m/s", 0.0, 10.0, "design: horizontal speed of \"vertical\"; was fast_law.arrive_vel_mps") \
    X(99, "fast_adjustment.thrust_lo_margin", fast_adjustment.thrust_lo_margin, (0.0), "-", 0.0, 0.9, "optimum: rotate and fall at the engine minimum; was fast_law.thrust_lo_margin") \
    X(100, "fast_adjustment.thrust_hi_margin", fast_adjustment.thrust_hi_margin, (0.0), "-", 0.0, 0.9, "optimum: null the horizontal speed at full thrust; was fast_law.thrust_hi_margin") \
    X(101, "nav_recover_s", nav_recover_s, (1.0), "s", 0.02, 60.0, "design: navigation valid this long leaves safe hold (hysteresis: as long as it takes to enter it)") \
    X(102, "coarse_floor_margin_m", coarse_floor_margin_m, (20.0), "m", 0.5, 500.0, "design: coarse avoidance safety net: below hover_alt_m - this, go to the hover (nominal arrival: 100 +- 0.5 m)") \
    X(103, "coarse_timeout_s", coarse_timeout_s, (300.0), "s", 10.0, 3000.0, "design: coarse avoidance safety net (nominal 48 s, 6x)") \
    X(104, "nav_filter_on", nav_filter_on, (1.0), "-", 0.0, 1.0, "design: 1 = navigate with the onboard filter from the raw sensors (issue 12); 0 = the solution in fsw_input_t (guidance tests)") \
    X(105, "target.lat_deg", target_lat_deg, (44.12), "deg", -90.0, 90.0, "brief: landing site 44.12 N (the harness uploads the scenario's [site])") \
    X(106, "target.lon_deg", target_lon_deg, (-19.51), "deg", -180.0, 360.0, "brief: landing site 19.51 W, east positive (the harness uploads the scenario's [site])") \
    X(107, "moon_rotation_radps", moon_rotation_radps, (2.6617e-6), "rad/s", -1e-4, 1e-4, "IAU: sidereal rotation of the Moon, 2 pi / 27.321661 d; the filter's omega and the ground-relative guidance (0: a non-rotating Moon)") \
    X(108, "descent_law", descent_law, (0.0), "-", 0.0, 1.0, "design: the law of phases 3-5: 0 = quintic (the design card's polynomial law, Apollo's), 1 = coast_brake (the fuel optimum's bang-bang structure)") \
    X(109, "braking_floor_margin_m", braking_floor_margin_m, (100.0), "m", 1.0, 1000.0, "design: main braking ends on its speed gate (the law brings the altitude); below braking_end_alt_m - this it ends whatever the speed (safety net; the beam reads up to ~70 m low over crater rims, issue 13 s4)") \
    X(110, "ignition_window_s", ignition_window_s, (0.0), "s", 0.0, 120.0, "design (issue 13): the engine-off coast before ignition lasts at most this; the predictor lights the engine when its descent ends over the target, first guess the window middle (the harness uploads 2 x the scenario orbit.coast_s, default.toml 20 s: 40 s); 0 (the library default, a start at perilune): lit at the first step")

/* clang-format on */

#endif /* FSW_PARAM_TABLE_H */
