// cmocka tests of the plant's raw sensors (issue 12 section 1, docs/sensors.md): attitude observer, Moon-fixed
// frame, IMU, star tracker, ray cast and laser range sensor, velocimeter, uplink, scenario keys.
// Every reference is computed here independently of the code under test: closed forms (rocket
// equation, sphere intersection, paraboloid bowl, ejecta falloff), hand computations, brute-force
// sampling, and sample statistics against their sigmas.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sil/attitude.hpp"
#include "sil/imu.hpp"
#include "sil/moon_frame.hpp"
#include "sil/plant.hpp"
#include "sil/range_sensor.hpp"
#include "sil/raw_sensors.hpp"
#include "sil/raycast.hpp"
#include "sil/scenario.hpp"
#include "sil/star_tracker.hpp"
#include "sil/terrain.hpp"
#include "sil/uplink.hpp"
#include "sil/velocimeter.hpp"

// cmocka last (its fail() macro clashes with std::basic_ios::fail()); no extern "C" of its own.
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
extern "C" {
#include <cmocka.h>
}

using sil::Quat;
using sil::Scenario;
using sil::Vec3;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kArcsec = kDeg / 3600.0;
constexpr double kDt = 0.02;  // [s] the fsw step

void check_near(double got, double want, double tol, const char* what, const char* file, int line) {
  if (std::fabs(got - want) <= tol) return;
  print_error("%s: got %.17g, want %.17g +- %.3g (off by %.3g)\n", what, got, want, tol, got - want);
  _fail(file, line);
}
#define NEAR(got, want, tol) check_near((got), (want), (tol), #got, __FILE__, __LINE__)

std::string repo_path(const std::string& rel) {
  std::string f = __FILE__;
  const std::string tail = "tests/sil/test_sensors_raw.cpp";
  if (f.size() >= tail.size() && f.compare(f.size() - tail.size(), tail.size(), tail) == 0) {
    return f.substr(0, f.size() - tail.size()) + rel;
  }
  return rel;
}

std::string temp_file(const std::string& text) {
  char name[] = "/tmp/test_sensors_raw_XXXXXX";
  const int fd = mkstemp(name);
  assert_true(fd >= 0);
  const ssize_t n = write(fd, text.data(), text.size());
  assert_true(n == static_cast<ssize_t>(text.size()));
  close(fd);
  return name;
}

/// The message load_scenario throws for `text`; fails when it loads.
std::string load_error(const std::string& text) {
  const std::string path = temp_file(text);
  std::string msg;
  try {
    (void)sil::load_scenario(path);
  } catch (const std::runtime_error& e) {
    msg = e.what();
  }
  unlink(path.c_str());
  if (msg.empty()) fail_msg("expected a load error for:\n%s", text.c_str());
  return msg;
}

void expect_contains(const std::string& s, const std::string& part) {
  if (s.find(part) != std::string::npos) return;
  fail_msg("'%s' does not contain '%s'", s.c_str(), part.c_str());
}

/// Mean and standard deviation of a sample.
struct Stats {
  double mean = 0, sd = 0;
};
Stats stats(const std::vector<double>& x) {
  Stats s;
  for (double v : x) s.mean += v;
  s.mean /= static_cast<double>(x.size());
  for (double v : x) s.sd += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(s.sd / static_cast<double>(x.size() - 1));
  return s;
}

/// A sample of n draws of sigma: its sd within 5 sigma of the sd's standard error (sigma / sqrt(2n)),
/// its mean within 5 standard errors (sigma / sqrt(n)).
void expect_gaussian(const std::vector<double>& x, double sigma) {
  const double n = static_cast<double>(x.size());
  const Stats s = stats(x);
  NEAR(s.mean, 0.0, 5.0 * sigma / std::sqrt(n));
  NEAR(s.sd, sigma, 5.0 * sigma / std::sqrt(2.0 * n));
}

/// An IMU without any error (every sigma and fixed value 0).
sil::ImuConfig perfect_imu() {
  sil::ImuConfig c;
  c.accel_bias_sigma_mps2 = c.accel_bias_rw_mps2_rts = c.accel_scale_sigma_ppm = 0;
  c.accel_misalign_sigma_rad = c.vrw_mps_rts = 0;
  c.gyro_bias_sigma_radps = c.gyro_bias_rw_radps_rts = c.gyro_scale_sigma_ppm = 0;
  c.gyro_misalign_sigma_rad = c.arw_rad_rts = 0;
  return c;
}

/// Site frame of the default scenario, for placing test points.
struct Site {
  Scenario sc;
  sil::Terrain terrain{sc};
  const sil::SiteFrame& f() const { return terrain.frame(); }
};

// ---------------------------------------------------------------- attitude

/// Initial roll: +z_B on the plant's axis, +x_B at nadir (the axis is horizontal at ignition), y_B east.
void test_attitude_initial_roll(void** /*state*/) {
  Scenario sc;
  const sil::PlantState x = sil::initial_state(sc);
  const sil::AttitudeObserver att(x.axis_mci, x.r_mci_m);
  const Quat& q = att.q_mci_b();
  NEAR(q.norm(), 1.0, 1e-15);
  NEAR((q * Vec3::UnitZ() - x.axis_mci).norm(), 0.0, 1e-14);
  const Vec3 nadir = -x.r_mci_m.normalized();
  NEAR((q * Vec3::UnitX() - nadir).norm(), 0.0, 1e-12);
  // y_B = z_B x x_B = (-north) x (-up) = north x up = east of the initial point.
  const Vec3 east = Vec3(0, 0, 1).cross(x.r_mci_m).normalized();
  NEAR((q * Vec3::UnitY() - east).norm(), 0.0, 1e-12);
}

/// A 90 deg pitch-up slew of the plant (axis from -north to up at 10 deg/s): z_B follows the axis
/// every step, each step's rotation is the slew limit about y_B (no roll: no z_B component), q
/// stays continuous, and at the end x_B points south (-north), as the rotation about -east says.
void test_attitude_slew_continuity(void** /*state*/) {
  Scenario sc;
  sil::Plant plant(sc);
  const sil::PlantState x0 = plant.state();
  const Vec3 up = x0.r_mci_m.normalized();
  const Vec3 north = -x0.axis_mci;
  sil::AttitudeObserver att(x0.axis_mci, x0.r_mci_m);
  sil::EngineCommand cmd;
  cmd.engine_on = false;
  cmd.dir_mci = up;
  const double step_rad = sc.vehicle.slew_rate_dps * kDeg * kDt;
  Quat q_prev = att.q_mci_b();
  double total_rad = 0.0;
  for (int k = 0; k < 500; ++k) {  // 10 s: 90 deg at 10 deg/s after 450 steps, then hold
    const Vec3 before = plant.state().axis_mci;
    plant.step(cmd, kDt);
    att.step(before, plant.state().axis_mci, kDt);
    const Quat& q = att.q_mci_b();
    NEAR((q * Vec3::UnitZ() - plant.state().axis_mci).norm(), 0.0, 1e-12);
    assert_true(q.dot(q_prev) > 0.0);  // sign continuity
    const double step_angle = att.dtheta_b_rad().norm();
    NEAR(2.0 * std::acos(std::min(1.0, std::fabs(q.dot(q_prev)))), step_angle, 1e-7);
    NEAR(step_angle, k < 450 ? step_rad : 0.0, 1e-9);
    NEAR(att.dtheta_b_rad().z(), 0.0, 1e-15);  // minimal rotation: never about the thrust axis
    NEAR(att.dtheta_b_rad().x(), 0.0, 1e-15);  // a pitch in the descent plane: about y_B only
    NEAR((att.rate_b_radps() - att.dtheta_b_rad() / kDt).norm(), 0.0, 1e-18);
    total_rad += att.dtheta_b_rad().y();
    q_prev = q;
  }
  // Rotation from -north toward up is about -east = -y_B: negative about y_B.
  NEAR(total_rad, -90.0 * kDeg, 1e-9);
  NEAR((att.q_mci_b() * Vec3::UnitZ() - up).norm(), 0.0, 1e-9);
  NEAR((att.q_mci_b() * Vec3::UnitX() + north).norm(), 0.0, 1e-9);
  assert_int_equal(att.resyncs(), 0);
}

/// Roll over a slew about a changing axis: the body never turns about z_B, so z_B . (the body
/// rotation vector) is 0 every step, while x_B keeps perpendicular to z_B (q stays a unit rotation).
void test_attitude_general_slew(void** /*state*/) {
  Scenario sc;
  sil::Plant plant(sc);
  sil::AttitudeObserver att(plant.state().axis_mci, plant.state().r_mci_m);
  sil::EngineCommand cmd;
  for (int k = 0; k < 1500; ++k) {
    const double a = 0.004 * k;
    cmd.dir_mci = Vec3(std::cos(a), std::sin(1.7 * a), 0.3 + std::sin(a));  // a wandering command
    const Vec3 before = plant.state().axis_mci;
    plant.step(cmd, kDt);
    att.step(before, plant.state().axis_mci, kDt);
    NEAR(att.dtheta_b_rad().z(), 0.0, 1e-15);
    NEAR((att.z_mci() - plant.state().axis_mci).norm(), 0.0, 1e-11);
    NEAR(att.q_mci_b().norm(), 1.0, 1e-14);
  }
}

// ---------------------------------------------------------------- Moon-fixed frame

/// R_mcmf_from_mci(t) = Rz(-omega t); a point fixed on the body moves at omega z x r in MCI.
void test_moon_frame(void** /*state*/) {
  const double w = sil::kMoonRotationRate_radps;
  NEAR(w, 2.6617e-6, 0.0);
  const double t = (kPi / 2) / w;  // a quarter turn
  const Vec3 x_f = sil::mcmf_from_mci(w, t) * Vec3::UnitX();
  NEAR((x_f - Vec3(0, -1, 0)).norm(), 0.0, 1e-12);  // the MCI x axis seen from the turned body
  NEAR((sil::mci_from_mcmf(w, t) * sil::mcmf_from_mci(w, t) - sil::Mat3::Identity()).norm(), 0.0, 1e-15);
  NEAR((sil::mcmf_from_mci(0.0, 1e6) - sil::Mat3::Identity()).norm(), 0.0, 0.0);  // omega 0: one frame
  const Vec3 p_f(1.2e6, -0.7e6, 1.1e6);  // fixed in MCMF
  const double h = 10.0;
  const Vec3 fd = (sil::mci_from_mcmf(w, 100.0 + h) * p_f - sil::mci_from_mcmf(w, 100.0 - h) * p_f) / (2 * h);
  const Vec3 r = sil::mci_from_mcmf(w, 100.0) * p_f;
  NEAR((fd - sil::surface_velocity_mci(w, r)).norm(), 0.0, 1e-9);
  // Hand: omega 2.6617e-6, r = (1738000, 0, 0): omega z x r = (0, 2.6617e-6 * 1738000, 0) = (0, 4.6260346, 0).
  NEAR((sil::surface_velocity_mci(w, Vec3(1738000, 0, 0)) - Vec3(0, 4.6260346, 0)).norm(), 0.0, 1e-12);
}

// ---------------------------------------------------------------- IMU

/// A constant-thrust burn along a fixed axis, flown by the plant: the summed true delta-v is the
/// rocket equation ve ln(m0/m1) along +z_B (no misalignment), and it matches the plant's own
/// velocity change minus the gravity integral.
void test_imu_truth_constant_thrust(void** /*state*/) {
  Scenario sc;
  sil::Plant plant(sc);
  sil::AttitudeObserver att(plant.state().axis_mci, plant.state().r_mci_m);
  sil::EngineCommand cmd;
  cmd.engine_on = true;
  cmd.thrust_N = 7500.0;
  cmd.dir_mci = plant.state().axis_mci;  // no slew
  const double m0 = plant.state().mass_kg;
  Vec3 sum_b = Vec3::Zero();
  Vec3 dv_kin = Vec3::Zero();
  for (int k = 0; k < 250; ++k) {  // 5 s
    const sil::PlantState before = plant.state();
    plant.step(cmd, kDt);
    att.step(before.axis_mci, plant.state().axis_mci, kDt);
    const sil::ImuTruth t = sil::imu_truth_of_step(sc, plant, before, att, kDt);
    sum_b += t.dv_b_mps;
    dv_kin += sil::kinematic_delta_v(before.v_mci_mps, plant.state().v_mci_mps, 0.5 * (before.r_mci_m + plant.state().r_mci_m),
                                     sc.moon.gm_m3ps2, kDt);
    NEAR(t.dtheta_b_rad.norm(), 0.0, 0.0);
  }
  const double m1 = plant.state().mass_kg;
  NEAR(m1, m0 - 7500.0 / 2940.0 * 5.0, 1e-9);
  const double rocket = 2940.0 * std::log(m0 / m1);
  NEAR(sum_b.z(), rocket, 1e-9);
  NEAR(sum_b.x(), 0.0, 1e-12);
  NEAR(sum_b.y(), 0.0, 1e-12);
  // The plant's kinematics (midpoint gravity) agree to the gravity integral's error.
  NEAR((att.q_mci_b() * sum_b - dv_kin).norm(), 0.0, 1e-6);
}

/// The thrust misalignment of [dispersion] shows in the body delta-v: 0.3 deg off +z_B.
void test_imu_truth_misalignment(void** /*state*/) {
  Scenario sc;
  sc.dispersion.thrust_dir_error_deg = 0.3;
  sc.dispersion.thrust_dir_azimuth_deg = 90.0;
  sil::Plant plant(sc);
  sil::AttitudeObserver att(plant.state().axis_mci, plant.state().r_mci_m);
  sil::EngineCommand cmd;
  cmd.engine_on = true;
  cmd.thrust_N = 5000.0;
  cmd.dir_mci = plant.state().axis_mci;
  const sil::PlantState before = plant.state();
  plant.step(cmd, kDt);
  att.step(before.axis_mci, plant.state().axis_mci, kDt);
  const Vec3 dv = sil::imu_truth_of_step(sc, plant, before, att, kDt).dv_b_mps;
  NEAR(std::atan2(std::hypot(dv.x(), dv.y()), dv.z()) / kDeg, 0.3, 1e-9);
  // Azimuth 90 deg tilts toward axis x east (plant.hpp); with z_B = axis, y_B = east: -x_B.
  NEAR(dv.y(), 0.0, 1e-12);
  assert_true(dv.x() < 0.0);
}

/// A constant-rate rotation: summed delta-angle = rate x time about the rotation axis (body).
void test_imu_truth_rotation(void** /*state*/) {
  const Vec3 r(1.75e6, 0, 0);
  Vec3 axis(0, 1, 0);
  sil::AttitudeObserver att(axis, r);  // z_B = +y, x_B = -x (nadir), y_B = z x x = -z
  const double rate = 3.0 * kDeg;  // [rad/s] about MCI x
  Vec3 sum = Vec3::Zero();
  for (int k = 0; k < 100; ++k) {
    const Vec3 before = axis;
    axis = Eigen::AngleAxisd(rate * kDt, Vec3::UnitX()) * axis;
    att.step(before, axis, kDt);
    NEAR((att.rate_b_radps() - rate * Vec3(-1, 0, 0)).norm(), 0.0, 1e-12);  // MCI x = -x_B
    sum += att.dtheta_b_rad();
  }
  NEAR(sum.x(), -rate * 2.0, 1e-12);
  NEAR(sum.y(), 0.0, 1e-14);
  NEAR(sum.z(), 0.0, 1e-14);
}

/// Bias and scale factor with their signs: +b on x adds b dt; +100 ppm on z scales by 1 + 1e-4;
/// gyro likewise; a perfect IMU returns the truth.
void test_imu_bias_scale(void** /*state*/) {
  const Vec3 dv(0.01, -0.02, 0.125), dth(1e-3, -2e-3, 5e-4);
  {
    sil::Imu perfect(perfect_imu());
    const sil::ImuSample s = perfect.measure(1.0, dv, dth, kDt);
    NEAR((s.dv_b_mps - dv).norm(), 0.0, 0.0);
    NEAR((s.dtheta_b_rad - dth).norm(), 0.0, 0.0);
    assert_true(s.valid);
  }
  sil::ImuConfig c = perfect_imu();
  c.accel_bias_mps2 = {{2.5e-4, 0, -1e-3}};
  c.accel_scale_ppm = {{0, 0, 100}};
  c.gyro_bias_radps = {{0, 1e-6, 0}};
  c.gyro_scale_ppm = {{-50, 0, 0}};
  sil::Imu imu(c);
  const sil::ImuSample s = imu.measure(1.0, dv, dth, kDt);
  NEAR(s.dv_b_mps.x(), dv.x() + 2.5e-4 * kDt, 1e-15);
  NEAR(s.dv_b_mps.y(), dv.y(), 1e-15);
  NEAR(s.dv_b_mps.z(), dv.z() * (1 + 1e-4) - 1e-3 * kDt, 1e-15);
  NEAR(s.dtheta_b_rad.x(), dth.x() * (1 - 50e-6), 1e-18);
  NEAR(s.dtheta_b_rad.y(), dth.y() + 1e-6 * kDt, 1e-18);
  NEAR(s.dtheta_b_rad.z(), dth.z(), 1e-18);
  NEAR(s.t_s, 1.0, 0.0);
  // The spike fault: added to the one sample whose interval (t - dt, t] holds the spike time.
  sil::ImuConfig cs = perfect_imu();
  cs.spike_time_s = 1.01;
  cs.spike_dv_b_mps = {{0, 5.0, 0}};
  cs.spike_dtheta_b_rad = {{0, 0, 0.1}};
  sil::Imu spiky(cs);
  for (int k = 48; k <= 53; ++k) {
    const sil::ImuSample m = spiky.measure(k * kDt, dv, dth, kDt);
    const bool hit = k == 51;  // (1.00, 1.02]
    NEAR(m.dv_b_mps.y(), dv.y() + (hit ? 5.0 : 0.0), 1e-12);
    NEAR(m.dtheta_b_rad.z(), dth.z() + (hit ? 0.1 : 0.0), 1e-12);
  }
}

/// White noise: (meas - truth) / sqrt(dt) has sd VRW / ARW; the bias walks by rw sqrt(dt) per step;
/// turn-on biases and misalignments over many seeds have their sigmas.
void test_imu_noise_statistics(void** /*state*/) {
  sil::ImuConfig c = perfect_imu();
  c.vrw_mps_rts = 1e-4;
  c.arw_rad_rts = 5.8178e-7;
  c.accel_bias_rw_mps2_rts = 1e-6;
  sil::Imu imu(c);
  const int n = 20000;
  std::vector<double> ea, eg, walk;
  const Vec3 dv(0, 0, 0.1), dth(1e-3, 0, 0);
  for (int k = 0; k < n; ++k) {
    const Vec3 b0 = imu.accel_bias_mps2();
    const sil::ImuSample s = imu.measure(k * kDt, dv, dth, kDt);
    ea.push_back((s.dv_b_mps - dv - b0 * kDt).y() / std::sqrt(kDt));
    eg.push_back((s.dtheta_b_rad - dth).z() / std::sqrt(kDt));
    walk.push_back((imu.accel_bias_mps2() - b0).x() / std::sqrt(kDt));
  }
  expect_gaussian(ea, 1e-4);
  expect_gaussian(eg, 5.8178e-7);
  expect_gaussian(walk, 1e-6);
  // Turn-on draws over seeds: the defaults' navigation-grade sigmas.
  const sil::ImuConfig d;
  std::vector<double> ba, sg, mis;
  for (unsigned long long seed = 1; seed <= 3000; ++seed) {
    sil::ImuConfig cs = d;
    cs.seed = seed;
    const sil::Imu im(cs);
    ba.push_back(im.accel_bias_mps2().z());
    sg.push_back((im.gyro_error_matrix()(1, 1) - 1.0) / 1e-6);
    mis.push_back(im.accel_error_matrix()(0, 2));
  }
  expect_gaussian(ba, d.accel_bias_sigma_mps2);
  expect_gaussian(sg, d.gyro_scale_sigma_ppm);
  expect_gaussian(mis, d.accel_misalign_sigma_rad);
}

/// The burn's specific-force integral against the rocket equation, and its zero-burn limit.
void test_imu_burn_closed_form(void** /*state*/) {
  const double F = 7500, ve = 2940, m0 = 1500, dt = 0.02;
  const double m1 = m0 - F / ve * dt;
  // (the reference's log(m0/m1) of a ratio 1 + 3e-5 keeps ~11 digits; the code uses log1p)
  NEAR(sil::burn_delta_v(F, m0, m1, Vec3::UnitZ(), dt).z(), ve * std::log(m0 / m1), 1e-11);
  NEAR(sil::burn_delta_v(F, m0, m0, Vec3::UnitZ(), dt).z(), F * dt / m0, 1e-15);  // no mass loss
  // On the ground: support = -g dt (upward, magnitude g dt).
  const Vec3 r(1734372.0, 0, 0);
  const Vec3 dv = sil::kinematic_delta_v(Vec3::Zero(), Vec3::Zero(), r, 4.9028e12, dt);
  NEAR(dv.x(), 4.9028e12 / (r.x() * r.x()) * dt, 1e-15);
}

// ---------------------------------------------------------------- star tracker

void test_star_tracker_noise_and_rate(void** /*state*/) {
  sil::StarTrackerConfig c;
  c.roll_sigma_arcsec = 50.0;
  sil::StarTracker st(c);
  const Quat q_true = Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  std::vector<double> ex, ey, ez;
  int valid = 0;
  const int steps = 50000;
  for (int k = 0; k < steps; ++k) {
    const sil::StarTrackerSample s = st.measure(k * kDt, q_true);
    if (!s.valid) continue;
    assert_int_equal(k % 10, 0);  // 5 Hz at 50 Hz: every 10th step, from step 0
    ++valid;
    assert_true(s.q_mci_b.dot(q_true) > 0.0);
    const Vec3 d = sil::rotation_vector_from_quat(q_true.conjugate() * s.q_mci_b);  // body-frame error
    ex.push_back(d.x());
    ey.push_back(d.y());
    ez.push_back(d.z());
  }
  assert_int_equal(valid, steps / 10);
  expect_gaussian(ex, 10 * kArcsec);
  expect_gaussian(ey, 10 * kArcsec);
  expect_gaussian(ez, 50 * kArcsec);
}

void test_star_tracker_outage(void** /*state*/) {
  sil::StarTrackerConfig c;
  c.outage.start_s = 100.0;
  c.outage.duration_s = 30.0;
  sil::StarTracker st(c);
  int inside = 0, after = 0, before = 0;
  for (int k = 0; k <= 10000; ++k) {
    const double t = k * kDt;
    const sil::StarTrackerSample s = st.measure(t, Quat::Identity());
    if (!s.valid) continue;
    if (t < 100.0 - 1e-9) ++before;
    else if (t < 130.0 - 1e-9) ++inside;
    else ++after;
  }
  assert_int_equal(inside, 0);
  assert_int_equal(before, 500);  // 0, 0.2, ..., 99.8
  assert_int_equal(after, 351);   // 130, ..., 200
  bool threw = false;
  try {
    c.rate_hz = 0;
    sil::StarTracker bad(c);
  } catch (const std::invalid_argument&) {
    threw = true;
  }
  assert_true(threw);
}

// ---------------------------------------------------------------- ray cast and range sensor

/// Flat ground is the sphere of radius R + elevation: a beam tilted from nadir hits it where the
/// line-sphere intersection says: s = -(r.u) - sqrt((r.u)^2 - |r|^2 + Rd^2).
void test_raycast_flat_tilted(void** /*state*/) {
  Site site;
  const double rd = site.sc.moon.radius_m + site.sc.site.elevation_m;
  const Vec3 up = site.f().up, north = site.f().north;
  for (double h : {5.0, 120.0, 3000.0, 15000.0}) {
    for (double tilt_deg : {0.0, 20.0, 45.0, 70.0}) {
      const Vec3 r = (rd + h) * up;
      const Vec3 u = (-std::cos(tilt_deg * kDeg) * up + std::sin(tilt_deg * kDeg) * north).normalized();
      const double b = r.dot(u);
      const double want = -b - std::sqrt(b * b - r.squaredNorm() + rd * rd);
      const sil::RayHit hit = sil::cast_ray(site.terrain, r, u, 60000.0);
      assert_true(hit.hit);
      NEAR(hit.range_m, want, 1e-3);  // the bisection tolerance
      if (h <= 3000.0) NEAR(hit.range_m, h / std::cos(tilt_deg * kDeg), 1e-2 * h / std::cos(tilt_deg * kDeg));  // ~ flat (curvature: 0.7 % at 3 km, 70 deg)
      assert_true(hit.march_steps < 200);
    }
  }
  // Upward and horizon-missing rays: no hit; a start below the ground: range 0.
  assert_false(sil::cast_ray(site.terrain, (rd + 100) * up, up, 20000.0).hit);
  assert_false(sil::cast_ray(site.terrain, (rd + 100) * up, north, 20000.0).hit);  // the horizon is 36 km away
  const sil::RayHit below = sil::cast_ray(site.terrain, (rd - 1) * up, -up, 100.0);
  assert_true(below.hit);
  NEAR(below.range_m, 0.0, 0.0);
}

/// A single crater (craters model with no population, no waves): a vertical ray over the centre
/// hits the floor at rim - depth; a tilted ray from inside hits the paraboloid where the quadratic
/// says; a low horizontal ray from outside hits the outer (ejecta) flank where
/// rim (x^-3 - e^-3) / (1 - e^-3) equals its height.
void test_raycast_single_crater(void** /*state*/) {
  Site site;
  sil::TerrainConfig tc;
  tc.model = "craters";
  tc.crater_density_per_m2 = 0.0;
  tc.boulder_density_per_m2 = 0.0;
  tc.regional_slope_deg = 0.0;
  sil::Crater c;
  c.diameter_m = 100.0;
  c.depth_m = 20.0;
  c.rim_m = 4.0;
  const sil::CraterField field(tc, {c});
  const sil::SiteFrame& f = site.f();
  const double off = field.mean_offset_m();
  const sil::AltitudeFn alt = [&](const Vec3& p) {
    double e = 0, n = 0;
    f.local_from_mci(p, &e, &n);
    return p.norm() - (f.datum_radius_m + field.height_m(e, n));
  };
  const double R = 50.0, ext = tc.ejecta_extent;
  // Vertical over the centre from 200 m above the datum: floor at rim - depth - offset.
  const Vec3 top = f.mci_from_local(0, 0, 200.0);
  const sil::RayHit v = sil::cast_ray(alt, top, -top.normalized(), 1000.0);
  assert_true(v.hit);
  NEAR(v.range_m, 200.0 - (c.rim_m - c.depth_m - off), 1e-3);
  // Tilted 30 deg toward east from 30 m above the datum over the centre: z(s) = H - s cos a,
  // x(s) = s sin a on the bowl h = rim - depth (1 - x^2/R^2) - off:
  // depth sin^2 a / R^2 s^2 + cos a s + (rim - depth - off - H) = 0.
  const double H = 30.0, a = 30.0 * kDeg;
  const double qa = c.depth_m * std::sin(a) * std::sin(a) / (R * R), qb = std::cos(a), qc = c.rim_m - c.depth_m - off - H;
  const double s_bowl = (-qb + std::sqrt(qb * qb - 4 * qa * qc)) / (2 * qa);
  assert_true(s_bowl * std::sin(a) < R);  // the hit is inside the bowl
  const Vec3 o = f.mci_from_local(0, 0, H);
  const Vec3 u = (-std::cos(a) * f.up + std::sin(a) * f.east).normalized();
  const sil::RayHit t = sil::cast_ray(alt, o, u, 1000.0);
  assert_true(t.hit);
  NEAR(t.range_m, s_bowl, 2e-2);  // the tangent plane vs the datum sphere: < 1 mm over 30 m
  // Horizontal (in the site plane) at 2 m above the surroundings from 3 R east, looking west:
  // hits the ejecta flank at x = ((z - off')(1 - e^-3) / rim + e^-3)^(-1/3), z relative to the
  // crater's own zero (off: the field's offset). Start point height z0 = 2 m + off above the datum... the
  // field there is -off, so the ray runs 2 m above the local ground.
  const double z = 2.0;  // above the crater's zero level
  const double e3 = std::pow(ext, -3.0);
  const double x_hit = std::pow(z * (1 - e3) / c.rim_m + e3, -1.0 / 3.0);
  const Vec3 o2 = f.mci_from_local(3 * R, 0, z - off);
  const Vec3 far = f.mci_from_local(-3 * R, 0, z - off);
  const sil::RayHit rim = sil::cast_ray(alt, o2, far - o2, 1000.0);
  assert_true(rim.hit);
  NEAR(rim.range_m, 3 * R - x_hit * R, 0.05);
  // A ray passing 1 m above the rim crest misses the crater entirely (reaches its range).
  const Vec3 o3 = f.mci_from_local(3 * R, 0, c.rim_m + 1.0 - off);
  assert_false(sil::cast_ray(alt, o3, f.mci_from_local(-3 * R, 0, c.rim_m + 1.0 - off) - o3, 6 * R).hit);
}

/// Brute force on a rough terrain (the craters scenario with its boulders) and a DEM: the march
/// finds the first crossing that dense 1 cm sampling finds, for tilted rays from low heights.
void check_first_crossing(const sil::Terrain& terrain, double h, double tilt_deg, double az_deg, double e0, double n0) {
  const sil::SiteFrame& f = terrain.frame();
  const Vec3 o = f.mci_from_local(e0, n0, terrain.height_m(f.mci_from_local(e0, n0, 0.0)) - terrain.datum_m() + h);
  const Vec3 horiz = std::cos(az_deg * kDeg) * f.north + std::sin(az_deg * kDeg) * f.east;
  const Vec3 u = (-std::cos(tilt_deg * kDeg) * f.up + std::sin(tilt_deg * kDeg) * horiz).normalized();
  const double max_range = 400.0;
  double s_brute = -1;
  for (double s = 0.0; s <= max_range; s += 0.01) {
    if (terrain.altitude_m(o + s * u) <= 0.0) {
      s_brute = s;
      break;
    }
  }
  const sil::RayHit hit = sil::cast_ray(terrain, o, u, max_range);
  assert_true(s_brute > 0);
  assert_true(hit.hit);
  NEAR(hit.range_m, s_brute, 0.011);
  NEAR(terrain.altitude_m(hit.point), 0.0, 1e-3);
}

void test_raycast_rough_terrain_and_dem(void** /*state*/) {
  const Scenario craters = sil::load_scenario(repo_path("sil/scenarios/craters.toml"));
  const sil::Terrain tc(craters);
  for (int i = 0; i < 12; ++i) check_first_crossing(tc, 4.0 + 7.0 * i, 10.0 + 5.0 * i, 30.0 * i, 17.0 * i - 90, 11.0 * i - 60);
  const Scenario dem = sil::load_scenario(repo_path("sil/scenarios/dem_spole.toml"));
  const sil::Terrain td(dem);
  for (int i = 0; i < 6; ++i) check_first_crossing(td, 5.0 + 20.0 * i, 15.0 + 10.0 * i, 60.0 * i, 40.0 * i - 100, 25.0 * i);
}

/// The terrain is fixed to the rotating body: a vehicle over a turned site sees the same ground as
/// it would over the unturned site at omega = 0.
void test_raycast_rotating_terrain(void** /*state*/) {
  const Scenario sc = sil::load_scenario(repo_path("sil/scenarios/craters.toml"));
  const sil::Terrain terrain(sc);
  const double w = 2.6617e-6, t = 600.0;  // 1.6e-3 rad: ~2.8 km at the site
  const Vec3 r_f = terrain.frame().mci_from_local(30.0, -20.0, 150.0);
  const Vec3 u_f = (-terrain.frame().up + 0.4 * terrain.frame().east).normalized();
  const sil::RayHit fixed = sil::slant_range(terrain, 0.0, t, r_f, u_f, 5000.0);
  const sil::Mat3 i_from_f = sil::mci_from_mcmf(w, t);
  const sil::RayHit turned = sil::slant_range(terrain, w, t, i_from_f * r_f, i_from_f * u_f, 5000.0);
  assert_true(fixed.hit && turned.hit);
  NEAR(turned.range_m, fixed.range_m, 1e-6);
  // Without the rotation the same MCI ray would see other ground.
  const sil::RayHit wrong = sil::slant_range(terrain, 0.0, t, i_from_f * r_f, i_from_f * u_f, 5000.0);
  assert_true(std::fabs(wrong.range_m - fixed.range_m) > 1e-3 || !wrong.hit);
}

/// Range sensor: validity limits, noise 0.1 % + 0.1 m, bias, the 50 m bias-step fault, dropouts.
/// Vertical over flat ground: the short beam (-z_B) reads the height exactly (a radial ray), the
/// long beam (70 deg from -z_B) the sphere intersection.
void test_range_sensor(void** /*state*/) {
  Site site;
  const double rd = site.sc.moon.radius_m + site.sc.site.elevation_m;
  const Vec3 up = site.f().up;
  const Quat q = sil::attitude_from_axis(up, -up);  // axis vertical
  sil::RangeSensorConfig c;
  c.sigma_m = 0.0;
  c.sigma_fraction = 0.0;
  c.bias_m = 0.5;
  c.fault_time_s = 100.0;
  c.fault_bias_step_m = 50.0;
  c.dropout.start_s = 200.0;
  c.dropout.duration_s = 10.0;
  sil::RangeSensor rs(c, 0.0);
  NEAR(std::acos(-(q * rs.beams_b()[0]).dot(up)) / kDeg, 70.0, 1e-9);
  NEAR(std::acos(-(q * rs.beams_b()[1]).dot(up)) / kDeg, 0.0, 1e-6);
  const Vec3 r = (rd + 1000) * up;
  const sil::RangeSample a = rs.measure(99.98, r, q, site.terrain);
  assert_true(a.valid[0] && a.valid[1]);
  NEAR(a.true_range_m[1], 1000.0, 1e-3);
  const Vec3 u = q * rs.beams_b()[0];
  const double b = r.dot(u);
  NEAR(a.true_range_m[0], -b - std::sqrt(b * b - r.squaredNorm() + rd * rd), 1e-3);
  NEAR(a.range_m[0], a.true_range_m[0] + 0.5, 1e-9);
  NEAR(a.range_m[1], a.true_range_m[1] + 0.5, 1e-9);
  const sil::RangeSample f = rs.measure(100.0, r, q, site.terrain);
  NEAR(f.range_m[0], f.true_range_m[0] + 50.5, 1e-9);  // the lying sensor, both beams
  NEAR(f.range_m[1], f.true_range_m[1] + 50.5, 1e-9);
  const sil::RangeSample d = rs.measure(205.0, r, q, site.terrain);
  assert_false(d.valid[0] || d.valid[1]);  // dropout
  NEAR(d.range_m[1], 0.0, 0.0);
  assert_true(rs.measure(210.0, r, q, site.terrain).valid[1]);
  // Limits on the short beam: below 1 m and beyond 20 km invalid; just inside valid.
  assert_false(rs.measure(1.0, (rd + 0.5) * up, q, site.terrain).valid[1]);
  assert_true(rs.measure(1.0, (rd + 1.2) * up, q, site.terrain).valid[1]);
  assert_false(rs.measure(1.0, (rd + 20001) * up, q, site.terrain).valid[1]);
  assert_true(rs.measure(1.0, (rd + 19999) * up, q, site.terrain).valid[1]);
  // Noise: sd = 0.1 m + 0.1 % of range at 3 km, each beam.
  sil::RangeSensor noisy(sil::RangeSensorConfig(), 0.0);
  std::vector<double> e0, e1;
  double rho0 = 0, rho1 = 0;
  for (int k = 0; k < 4000; ++k) {
    const sil::RangeSample s = noisy.measure(k * kDt, (rd + 3000) * up, q, site.terrain);
    assert_true(s.valid[0] && s.valid[1]);
    rho0 = s.true_range_m[0];
    rho1 = s.true_range_m[1];
    e0.push_back(s.range_m[0] - s.true_range_m[0]);
    e1.push_back(s.range_m[1] - s.true_range_m[1]);
  }
  expect_gaussian(e0, 0.1 + 0.001 * rho0);
  expect_gaussian(e1, 0.1 + 0.001 * rho1);
}

/// The default long beam sees the ground at ignition (17.6 km above the terrain, axis horizontal)
/// within the 20 km range; the short beam (horizontal then) sees nothing; no velocimeter beam is in
/// range; the IMU reads zero at step 0 and the star tracker has its first sample.
void test_range_default_geometry(void** /*state*/) {
  Scenario sc;
  sil::Plant plant(sc);
  sil::RawSensors raw(sc, plant);
  const sil::RawMeasurements m = raw.initial(plant);
  assert_true(m.range.valid[0]);
  assert_true(m.range.true_range_m[0] > 18000.0 && m.range.true_range_m[0] < 19500.0);
  assert_false(m.range.valid[1]);
  assert_true(m.star.valid);
  NEAR(m.imu.dv_b_mps.norm() + m.imu.dtheta_b_rad.norm(), 0.0, 0.0);
  for (bool v : m.vel.valid) assert_false(v);
  // Pitched up by 20 deg (late main braking): the long beam is 0 deg... 2 deg off nadir.
  const Vec3 up = plant.state().r_mci_m.normalized();
  const Vec3 axis = (std::cos(20 * kDeg) * plant.state().axis_mci + std::sin(20 * kDeg) * up).normalized();
  const Quat q = sil::attitude_from_axis(axis, -up);
  sil::RangeSensor rs(sc.range_sensor, 0.0);
  NEAR(std::acos(-(q * rs.beams_b()[0]).dot(up)) / kDeg, 0.0, 1e-6);  // 90 - 20 - 70
}

// ---------------------------------------------------------------- velocimeter

/// Beams: unit, on a 20 deg cone about the range beam, 90 deg apart in azimuth.
void test_velocimeter_beams(void** /*state*/) {
  const sil::VelocimeterConfig c;
  const auto e = sil::velocimeter_beams(c);
  const Vec3 centre = Vec3(c.center_b[0], c.center_b[1], c.center_b[2]).normalized();
  for (int k = 0; k < 4; ++k) {
    NEAR(e[k].norm(), 1.0, 1e-15);
    NEAR(std::acos(e[k].dot(centre)) / kDeg, 20.0, 1e-9);
  }
  // Opposite beams are symmetric about the centre.
  NEAR(((e[0] + e[2]).normalized() - centre).norm(), 0.0, 1e-12);
  NEAR(((e[1] + e[3]).normalized() - centre).norm(), 0.0, 1e-12);
  // Non-coplanar: they span 3-D velocity.
  Eigen::Matrix<double, 4, 3> h;
  for (int k = 0; k < 4; ++k) h.row(k) = e[k].transpose();
  using Lu = Eigen::FullPivLU<Eigen::Matrix<double, 4, 3>>;
  assert_int_equal(Lu(h).rank(), 3);
}

/// Closed form m_i = e_i . (v - omega z x r), with omega = 0 and with the real rate against the hand
/// computation omega z x r = (0, 4.6260346, 0) at r = (1738000, 0, 0).
void test_velocimeter_closed_form(void** /*state*/) {
  Scenario sc;  // flat: the datum sphere, the same under any rotation
  const sil::Terrain terrain(sc);
  const Vec3 r(1738000.0, 0, 0);  // 3628 m above the datum (R + elevation = 1734372 m)
  const Vec3 v(-12.0, 3.0, -1.5);
  const Quat q = sil::attitude_from_axis(Vec3::UnitX(), -Vec3::UnitX());  // axis up (vertical)
  sil::VelocimeterConfig c;
  c.sigma_mps = c.sigma_fraction = c.scale_sigma = 0.0;
  for (double w : {0.0, 2.6617e-6}) {
    sil::Velocimeter vm(c, w);
    const sil::VelocimeterSample s = vm.measure(50.0, r, v, q, terrain);
    const Vec3 v_rel = w == 0.0 ? v : Vec3(v - Vec3(0, 4.6260346, 0));
    for (int k = 0; k < 4; ++k) {
      const Vec3 e = q * vm.beams_b()[static_cast<size_t>(k)];
      assert_true(s.valid[k]);
      NEAR(s.vel_mps[k], e.dot(v_rel), 1e-9);
      assert_true(e.dot(r) < 0.0);  // looking down: a descent (v . up < 0) reads positive
    }
  }
  // The rotation term matters: it differs by up to |omega x r| = 4.6 m/s.
  sil::Velocimeter v0(c, 0.0), v1(c, 2.6617e-6);
  const double d = v1.measure(0, r, v, q, terrain).vel_mps[0] - v0.measure(0, r, v, q, terrain).vel_mps[0];
  NEAR(d, -(q * v0.beams_b()[0]).dot(Vec3(0, 4.6260346, 0)), 1e-9);
  assert_true(std::fabs(d) > 0.1);
  // Noise 0.02 m/s + 0.1 % of the reading; scale errors over seeds with their sigma.
  sil::VelocimeterConfig cn;
  cn.scale_sigma = 0.0;
  sil::Velocimeter vn(cn, 0.0);
  std::vector<double> err;
  double reading = 0;
  for (int k = 0; k < 4000; ++k) {
    const sil::VelocimeterSample s = vn.measure(k * kDt, r, v, q, terrain);
    err.push_back(s.vel_mps[1] - s.true_vel_mps[1]);
    reading = s.true_vel_mps[1];
  }
  expect_gaussian(err, 0.02 + 0.001 * std::fabs(reading));
  std::vector<double> sf;
  for (unsigned long long seed = 1; seed <= 2000; ++seed) {
    sil::VelocimeterConfig cs;
    cs.seed = seed;
    sf.push_back(sil::Velocimeter(cs, 0.0).scale_errors()[2]);
  }
  expect_gaussian(sf, 5e-4);
}

/// Valid only below the 5 km range: vertical, every beam is 20 deg off nadir, slant h / cos 20:
/// 4895 m at 4600 m (valid), 5108 m at 4800 m (not).
void test_velocimeter_validity(void** /*state*/) {
  Site site;
  const double rd = site.sc.moon.radius_m + site.sc.site.elevation_m;
  const Vec3 up = site.f().up;
  const Quat q = sil::attitude_from_axis(up, -up);
  sil::Velocimeter vm(sil::VelocimeterConfig(), 0.0);
  const sil::VelocimeterSample lo = vm.measure(0, (rd + 4600) * up, Vec3::Zero(), q, site.terrain);
  const sil::VelocimeterSample hi = vm.measure(0, (rd + 4800) * up, Vec3::Zero(), q, site.terrain);
  for (int k = 0; k < 4; ++k) {
    assert_true(lo.valid[k]);
    NEAR(lo.true_range_m[k], 4600.0 / std::cos(20 * kDeg), 1.0);
    assert_false(hi.valid[k]);
    NEAR(hi.vel_mps[k], 0.0, 0.0);
  }
}

/// Stuck beam: from the fault time it repeats its last reading (still valid) while the truth moves;
/// the others follow. Lost beam: invalid from the fault time.
void test_velocimeter_faults(void** /*state*/) {
  Site site;
  const double rd = site.sc.moon.radius_m + site.sc.site.elevation_m;
  const Vec3 up = site.f().up;
  const Quat q = sil::attitude_from_axis(up, -up);
  sil::VelocimeterConfig c;
  c.sigma_mps = c.sigma_fraction = c.scale_sigma = 0.0;
  c.fault_mode = "stuck";
  c.fault_beam = 2;
  c.fault_time_s = 10.0;
  sil::Velocimeter vm(c, 0.0);
  double last = 0;
  for (int k = 0; k < 1000; ++k) {
    const double t = k * kDt;
    const Vec3 v = (-5.0 + 0.1 * t) * up + 0.3 * t * site.f().east;
    const sil::VelocimeterSample s = vm.measure(t, (rd + 500) * up, v, q, site.terrain);
    for (int b = 0; b < 4; ++b) assert_true(s.valid[b]);
    if (t < 10.0 - 1e-9) {
      last = s.vel_mps[2];
      NEAR(s.vel_mps[2], s.true_vel_mps[2], 1e-12);
    } else {
      NEAR(s.vel_mps[2], last, 0.0);
      NEAR(s.vel_mps[0], s.true_vel_mps[0], 1e-12);
    }
  }
  c.fault_mode = "lost";
  sil::Velocimeter lost(c, 0.0);
  assert_true(lost.measure(9.98, (rd + 500) * up, Vec3::Zero(), q, site.terrain).valid[2]);
  const sil::VelocimeterSample s = lost.measure(10.0, (rd + 500) * up, Vec3::Zero(), q, site.terrain);
  assert_false(s.valid[2]);
  assert_true(s.valid[1]);
}

// ---------------------------------------------------------------- uplink

void test_uplink_statistics(void** /*state*/) {
  const Vec3 r(1.2e6, -0.3e6, 1.25e6), v(100.0, -1600.0, 400.0);
  std::vector<double> ex, ey, vz, cross;
  for (unsigned long long seed = 1; seed <= 4000; ++seed) {
    sil::UplinkConfig c;
    c.seed = seed;
    const sil::Uplink u = sil::draw_uplink(c, 0.0, r, v);
    ex.push_back(u.r0_mci_m.x() - r.x());
    ey.push_back(u.r0_mci_m.y() - r.y());
    vz.push_back(u.v0_mci_mps.z() - v.z());
    cross.push_back((u.r0_mci_m.x() - r.x()) * (u.r0_mci_m.y() - r.y()) / (30.0 * 30.0));
    if (seed == 1) {
      NEAR(u.cov(0, 0), 900.0, 1e-12);
      NEAR(u.cov(5, 5), 9e-4, 1e-18);
      NEAR(u.cov(0, 1) + u.cov(0, 3) + u.cov(2, 5), 0.0, 0.0);
      NEAR(u.t_s, 0.0, 0.0);
    }
  }
  expect_gaussian(ex, 30.0);
  expect_gaussian(ey, 30.0);
  expect_gaussian(vz, 0.03);
  NEAR(stats(cross).mean, 0.0, 5.0 / std::sqrt(4000.0));  // uncorrelated axes
}

// ---------------------------------------------------------------- scenario keys

void test_scenario_sections(void** /*state*/) {
  // Every shipped scenario loads with the defaults.
  for (const char* f : {"default", "craters", "west_light", "dem_spole"}) {
    const Scenario sc = sil::load_scenario(repo_path(std::string("sil/scenarios/") + f + ".toml"));
    NEAR(sc.moon.rotation_rate_radps, 2.6617e-6, 0.0);
    NEAR(sc.star_tracker.rate_hz, 5.0, 0.0);
    NEAR(sc.uplink.pos_sigma_m, 30.0, 0.0);
  }
  const std::string path = temp_file(
      "[moon]\nrotation_rate_radps = 0\n"
      "[imu]\nseed = 5\naccel_bias_mps2 = [1e-4, 0, -2e-4]\narw_rad_rts = 1e-6\nspike_time_s = 200\nspike_dv_b_mps = [0, 0, 3]\n"
      "[star_tracker]\nrate_hz = 2\noutage_start_s = 100\noutage_duration_s = 30\n"
      "[range_sensor]\nshort_beam_b = [0, 0.1, -1]\nfault_time_s = 300\nfault_bias_step_m = 50\ndropout_start_s = 50\ndropout_duration_s = 10\n"
      "[velocimeter]\nfault_mode = \"stuck\"\nfault_beam = 3\nfault_time_s = 500\ncone_half_angle_deg = 25\n"
      "[uplink]\npos_sigma_m = 100\nvel_sigma_mps = 0.1\n");
  const Scenario sc = sil::load_scenario(path);
  unlink(path.c_str());
  NEAR(sc.moon.rotation_rate_radps, 0.0, 0.0);
  assert_int_equal(sc.imu.seed, 5);
  NEAR(sc.imu.accel_bias_mps2[2], -2e-4, 0.0);
  NEAR(sc.imu.arw_rad_rts, 1e-6, 0.0);
  NEAR(sc.imu.spike_time_s, 200.0, 0.0);
  NEAR(sc.imu.spike_dv_b_mps[2], 3.0, 0.0);
  NEAR(sc.star_tracker.outage.duration_s, 30.0, 0.0);
  NEAR(sc.range_sensor.short_beam_b[1], 0.1, 0.0);
  NEAR(sc.range_sensor.long_beam_b[2], -0.34202014332566873, 0.0);
  NEAR(sc.range_sensor.fault_bias_step_m, 50.0, 0.0);
  NEAR(sc.range_sensor.dropout.start_s, 50.0, 0.0);
  assert_string_equal(sc.velocimeter.fault_mode.c_str(), "stuck");
  assert_int_equal(sc.velocimeter.fault_beam, 3);
  NEAR(sc.uplink.vel_sigma_mps, 0.1, 0.0);
}

/// Each bad value is rejected at its line with the key, the value and the rule.
void test_scenario_bad_values(void** /*state*/) {
  struct Case {
    const char* text;
    const char* expected;
  };
  const Case cases[] = {
      {"[velocimeter]\nfault_mode = \"bent\"\n", ":2: velocimeter.fault_mode = \"bent\" unknown"},
      {"[velocimeter]\nfault_beam = 4\n", ":2: velocimeter.fault_beam = 4 out of range"},
      {"[range_sensor]\nlong_beam_b = [0, 0]\n", "expects 3 numbers [x, y, z] (body axes), got 2"},
      {"[range_sensor]\nshort_beam_b = [0, 0, 0]\n", ":2: range_sensor.short_beam_b = 0 out of range: must be a non-zero"},
      {"[range_sensor]\nmin_range_m = 30000\n", ":2: range_sensor.min_range_m = 30000 out of range"},
      {"[star_tracker]\nrate_hz = 0\n", ":2: star_tracker.rate_hz = 0 out of range"},
      {"[star_tracker]\noutage_duration_s = -1\n", "star_tracker.outage_duration_s = -1 out of range"},
      {"[imu]\nvrw_mps_rts = -1e-4\n", ":2: imu.vrw_mps_rts = -0.0001 out of range"},
      {"[imu]\ngyro_bias_radps = [0, 1, 0]\n", "imu.gyro_bias_radps = 1 out of range"},
      {"[moon]\nrotation_rate_radps = 0.01\n", ":2: moon.rotation_rate_radps = 0.01 out of range"},
      {"[uplink]\npos_sigma_m = -30\n", ":2: uplink.pos_sigma_m = -30 out of range"},
      {"[uplink]\nvel_sigma = 1\n", "unknown key 'vel_sigma' in section [uplink]"},
      {"[uplink]\npos_sigma_m = nan\n", "non-finite number"},
  };
  for (const Case& c : cases) expect_contains(load_error(c.text), c.expected);
}

// ---------------------------------------------------------------- the suite over a landing-like run

/// The suite following the plant through a burn with a slew: IMU, star tracker and attitude agree,
/// the time tags are the plant's, and the IMU's summed delta-angle rebuilds the attitude.
void test_raw_sensors_follow_plant(void** /*state*/) {
  Scenario sc;
  sc.imu = perfect_imu();
  sil::Plant plant(sc);
  sil::RawSensors raw(sc, plant);
  (void)raw.initial(plant);
  Quat q_nav = raw.attitude().q_mci_b();
  const Vec3 up = plant.state().r_mci_m.normalized();
  sil::EngineCommand cmd;
  cmd.engine_on = true;
  cmd.thrust_N = 7500;
  cmd.dir_mci = (plant.state().axis_mci + 0.5 * up).normalized();
  for (int k = 1; k <= 300; ++k) {
    const sil::PlantState before = plant.state();
    plant.step(cmd, kDt);
    const sil::RawMeasurements m = raw.step(plant, before, kDt);
    NEAR(m.imu.t_s, k * kDt, 1e-9);
    NEAR(m.range.t_s, plant.state().t_s, 0.0);
    q_nav = (q_nav * sil::quat_from_rotation_vector(m.imu.dtheta_b_rad)).normalized();
    // the specific force is along z_B (no misalignment) with the rocket equation's size
    NEAR(std::hypot(m.imu.dv_b_mps.x(), m.imu.dv_b_mps.y()), 0.0, 1e-12);
    NEAR(m.imu.dv_b_mps.z(), 2940.0 * std::log(before.mass_kg / plant.state().mass_kg), 1e-12);
  }
  NEAR(sil::rotation_vector_from_quat(q_nav.conjugate() * raw.attitude().q_mci_b()).norm(), 0.0, 1e-12);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_attitude_initial_roll),
      cmocka_unit_test(test_attitude_slew_continuity),
      cmocka_unit_test(test_attitude_general_slew),
      cmocka_unit_test(test_moon_frame),
      cmocka_unit_test(test_imu_truth_constant_thrust),
      cmocka_unit_test(test_imu_truth_misalignment),
      cmocka_unit_test(test_imu_truth_rotation),
      cmocka_unit_test(test_imu_bias_scale),
      cmocka_unit_test(test_imu_noise_statistics),
      cmocka_unit_test(test_imu_burn_closed_form),
      cmocka_unit_test(test_star_tracker_noise_and_rate),
      cmocka_unit_test(test_star_tracker_outage),
      cmocka_unit_test(test_raycast_flat_tilted),
      cmocka_unit_test(test_raycast_single_crater),
      cmocka_unit_test(test_raycast_rough_terrain_and_dem),
      cmocka_unit_test(test_raycast_rotating_terrain),
      cmocka_unit_test(test_range_sensor),
      cmocka_unit_test(test_range_default_geometry),
      cmocka_unit_test(test_velocimeter_beams),
      cmocka_unit_test(test_velocimeter_closed_form),
      cmocka_unit_test(test_velocimeter_validity),
      cmocka_unit_test(test_velocimeter_faults),
      cmocka_unit_test(test_uplink_statistics),
      cmocka_unit_test(test_scenario_sections),
      cmocka_unit_test(test_scenario_bad_values),
      cmocka_unit_test(test_raw_sensors_follow_plant),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
