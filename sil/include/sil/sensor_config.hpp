// Configuration of the plant's raw sensors (issue 12, docs/sensors.md conventions): IMU, star
// tracker, laser range sensor, velocimeter and the ground-tracking uplink. One place for every
// default, each with its source; the scenario sections [imu], [star_tracker], [range_sensor],
// [velocimeter], [uplink] set them (sil/src/scenario.cpp validates them). docs/sensors.md explains
// the models. Vectors in body axes are [x_B, y_B, z_B]: +z_B the thrust axis, +x_B toward nadir at
// ignition (sil/attitude.hpp).
#pragma once

#include <array>
#include <string>

namespace sil {

/// A time window [start_s, start_s + duration_s) of simulation time; duration 0 = never.
struct TimeWindow {
  double start_s = 0.0;     ///< [s] since ignition
  double duration_s = 0.0;  ///< [s] 0: no window
  bool contains(double t_s) const { return duration_s > 0.0 && t_s >= start_s && t_s < start_s + duration_s; }
};

/// Strapdown IMU. Defaults: a navigation-grade ring-laser-gyro IMU of the Honeywell HG9900 class
/// (brochure N61-1638-000-000, 1-sigma: accelerometer bias 25 ug, scale factor 100 ppm; gyro bias
/// 0.0035 deg/h, scale factor 5 ppm, ARW 0.002 deg/sqrt(h)). The brochure gives no VRW, bias random
/// walk or misalignment; those three are project values (stated at each field).
/// Turn-on values (bias, scale, misalignment) = the fixed value + sigma x a seeded Gaussian.
struct ImuConfig {
  unsigned long long seed = 12;  ///< generator of the turn-on draws and of the noise
  // accelerometers
  double accel_bias_sigma_mps2 = 2.4517e-4;        ///< [m/s^2] 25 ug (HG9900), per axis turn-on
  std::array<double, 3> accel_bias_mps2{{0, 0, 0}};  ///< [m/s^2] fixed part, body axes
  double accel_bias_rw_mps2_rts = 8.2e-7;          ///< [m/s^2/sqrt(s)] project: 5 ug growth in 1 h
  double accel_scale_sigma_ppm = 100.0;            ///< [ppm] HG9900
  std::array<double, 3> accel_scale_ppm{{0, 0, 0}};  ///< [ppm] fixed part, per axis
  double accel_misalign_sigma_rad = 2.0e-5;        ///< [rad] project: 20 urad residual after calibration
  double vrw_mps_rts = 9.81e-5;                    ///< [m/s/sqrt(s)] project: 10 ug/sqrt(Hz) (quartz pendulous accelerometer class)
  // gyros
  double gyro_bias_sigma_radps = 1.6968e-8;        ///< [rad/s] 0.0035 deg/h (HG9900), per axis turn-on
  std::array<double, 3> gyro_bias_radps{{0, 0, 0}};  ///< [rad/s] fixed part, body axes
  double gyro_bias_rw_radps_rts = 8.1e-11;         ///< [rad/s/sqrt(s)] project: 0.001 deg/h growth in 1 h
  double gyro_scale_sigma_ppm = 5.0;               ///< [ppm] HG9900
  std::array<double, 3> gyro_scale_ppm{{0, 0, 0}};  ///< [ppm] fixed part, per axis
  double gyro_misalign_sigma_rad = 2.0e-5;         ///< [rad] project: 20 urad
  double arw_rad_rts = 5.8178e-7;                  ///< [rad/sqrt(s)] 0.002 deg/sqrt(h) (HG9900)
  // fault: a spike added to the one sample whose interval (t_{k-1}, t_k] holds spike_time_s
  double spike_time_s = 0.0;                           ///< [s]
  std::array<double, 3> spike_dv_b_mps{{0, 0, 0}};     ///< [m/s] body axes (0: no spike)
  std::array<double, 3> spike_dtheta_b_rad{{0, 0, 0}}; ///< [rad] body axes (0: no spike)
};

/// Star tracker: measured q_mci_b. Noise: docs/sensors.md's 10 arcsec 1-sigma per axis. A single head is
/// worse about its boresight (typically 5-10x); a lander carries two or more heads whose combined
/// solution is close to isotropic, so one figure per body axis is used (roll_sigma_arcsec can
/// make the boresight axis worse for a single-head study).
struct StarTrackerConfig {
  unsigned long long seed = 13;
  double rate_hz = 5.0;             ///< [Hz] docs/sensors.md default; a whole number of steps is not required
  double sigma_arcsec = 10.0;       ///< [arcsec] 1-sigma about x_B and y_B (cross-boresight for boresight z_B)
  double roll_sigma_arcsec = 10.0;  ///< [arcsec] 1-sigma about z_B
  TimeWindow outage;                ///< no measurement (valid = false) inside
};

/// Laser range sensor with two body-fixed beams, as Chang'e-3's (long-range beam from 15 km, the
/// short-range one below 3 km; issue 12). No single beam sees the ground near nadir both in main
/// braking (the thrust axis +z_B within ~26 deg of the horizon, pointing back along the track) and
/// once the axis is vertical: a beam b deg from -z_B toward +x_B is |90 - pitch - b| deg off nadir.
/// - long beam, 70 deg from -z_B toward +x_B: 18 deg off nadir at ignition (slant ~18.6 km from
///   17.6 km above the site's terrain, inside 20 km), through nadir during braking, 6 deg at the
///   3 km gate; 70 deg off nadir once vertical (not usable there);
/// - short beam along -z_B: nadir once the axis is vertical (from 2.4 km down to touchdown).
/// The flight software picks the beam (the geometry crosses over near 55 deg of pitch, in fast
/// adjustment). Ranges, noise and fault apply to both beams alike (one instrument).
struct RangeSensorConfig {
  unsigned long long seed = 14;
  std::array<double, 3> long_beam_b{{0.93969262078590838, 0.0, -0.34202014332566873}};  ///< [-] sin 70, 0, -cos 70 (normalised on use)
  std::array<double, 3> short_beam_b{{0.0, 0.0, -1.0}};  ///< [-] -z_B
  double min_range_m = 1.0;          ///< [m] docs/sensors.md
  double max_range_m = 20000.0;      ///< [m] docs/sensors.md
  double sigma_fraction = 0.001;     ///< [-] docs/sensors.md: 0.1 % of range ...
  double sigma_m = 0.1;              ///< [m] ... + 0.1 m, 1-sigma
  double bias_m = 0.0;               ///< [m] constant bias
  double fault_time_s = 0.0;         ///< [s] the "lying sensor": from here the bias steps ...
  double fault_bias_step_m = 0.0;    ///< [m] ... by this (0: no fault; issue 12 test: 50 m)
  TimeWindow dropout;                ///< valid = false inside
};

/// Velocimeter (microwave / Doppler): 4 beams on a cone of half-angle `cone_half_angle_deg` about
/// `center_b`, at azimuths azimuth0 + k 90 deg (velocimeter_beams()). Default: a bottom-mounted
/// set about -z_B (Chang'e-3-class), 20 deg cone: once the axis is vertical (2.4 km to touchdown,
/// where the velocity targets are) every beam is 20 deg off nadir; in main braking the beams look
/// 44 deg and more off nadir, so they enter their 5 km range only near the 3 km gate.
/// docs/sensors.md: noise 0.02 m/s + 0.1 %, 5 km max range.
struct VelocimeterConfig {
  unsigned long long seed = 15;
  std::array<double, 3> center_b{{0.0, 0.0, -1.0}};  ///< [-] cone axis, -z_B
  double cone_half_angle_deg = 20.0;  ///< [deg] project (Chang'e-3-class 4-beam Doppler geometry)
  double azimuth0_deg = 45.0;         ///< [deg] first beam's azimuth about the cone axis
  double max_range_m = 5000.0;        ///< [m] docs/sensors.md: valid when the beam's slant range is below
  double sigma_mps = 0.02;            ///< [m/s] docs/sensors.md ...
  double sigma_fraction = 0.001;      ///< [-] ... + 0.1 % of the reading, 1-sigma
  double scale_sigma = 5.0e-4;        ///< [-] per-beam turn-on scale-factor error, project (calibration)
  /// "none"; "stuck": from fault_time_s the beam repeats its last reading, still flagged valid
  /// (the lying beam); "lost": from fault_time_s the beam is invalid.
  std::string fault_mode = "none";
  unsigned long long fault_beam = 0;  ///< beam index 0..3 of the fault
  double fault_time_s = 0.0;          ///< [s] start of the fault
};

/// Ground-tracked initial state uplinked at ignition: the truth plus a draw of this covariance
/// (diagonal, MCI axes). 30 m / 0.03 m/s 1-sigma per axis: Chang'e-3's tracking, position overlap
/// about 30 m (Huang Y. et al. 2014, Chinese Science Bulletin 59; docs/montecarlo.md) and
/// v dr / r = 1692 m/s x 30 m / 1752 km = 0.029 m/s.
struct UplinkConfig {
  unsigned long long seed = 16;
  double pos_sigma_m = 30.0;    ///< [m] 1-sigma per MCI axis
  double vel_sigma_mps = 0.03;  ///< [m/s] 1-sigma per MCI axis
};

}  // namespace sil
