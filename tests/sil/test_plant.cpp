// cmocka tests of the plant library: geometry, Kepler orbit, engine, slew, touchdown, sensors
// and scenario files. Every reference is computed here independently of the code under test
// (closed forms, conservation laws, published constants, hand-counted lines).
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sil/monitor.hpp"
#include "sil/moon_frame.hpp"
#include "sil/plant.hpp"
#include "sil/terrain.hpp"
#include "sil/velocimeter.hpp"
#include "sil/scenario.hpp"

// cmocka last: its fail() macro would clash with std::basic_ios::fail() in the C++ headers.
// cmocka 1.1.5's header has no extern "C" of its own.
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
extern "C" {
#include <cmocka.h>
}

using sil::EngineCommand;
using sil::NavMeasurement;
using sil::NavSensor;
using sil::Plant;
using sil::PlantState;
using sil::Scenario;
using sil::Vec3;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// ---------------------------------------------------------------- helpers

void check_near(double got, double want, double tol, const char* what, const char* file,
                int line) {
  if (std::fabs(got - want) <= tol) return;
  print_error("%s: got %.17g, want %.17g +- %.3g (off by %.3g)\n", what, got, want, tol,
              got - want);
  _fail(file, line);
}
#define NEAR(got, want, tol) check_near((got), (want), (tol), #got, __FILE__, __LINE__)

/// Repository root as seen from this file (empty when compiled with a relative path from it).
std::string repo_path(const std::string& rel) {
  std::string f = __FILE__;
  const std::string tail = "tests/sil/test_plant.cpp";
  if (f.size() >= tail.size() && f.compare(f.size() - tail.size(), tail.size(), tail) == 0) {
    return f.substr(0, f.size() - tail.size()) + rel;
  }
  return rel;
}

/// Writes `text` to a fresh file under /tmp and returns its path (caller unlinks).
std::string temp_file(const std::string& text) {
  char name[] = "/tmp/test_plant_XXXXXX";
  const int fd = mkstemp(name);
  assert_true(fd >= 0);
  const ssize_t n = write(fd, text.data(), text.size());
  assert_true(n == static_cast<ssize_t>(text.size()));
  close(fd);
  return name;
}

/// Message of the runtime_error `f` throws; fails the test when it does not throw.
std::string thrown_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  fail_msg("expected a std::runtime_error");
  return "";
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

/// Specific orbital energy [m^2/s^2].
double energy(const PlantState& x, double gm) {
  return 0.5 * x.v_mci_mps.squaredNorm() - gm / x.r_mci_m.norm();
}

/// Unit vector at (lat, lon) [deg], written out here independently of sil::unit_from_latlon.
Vec3 radial(double lat_deg, double lon_deg) {
  const double la = lat_deg * kDeg, lo = lon_deg * kDeg;
  return Vec3(std::cos(la) * std::cos(lo), std::cos(la) * std::sin(lo), std::sin(la));
}
Vec3 east_of(double lon_deg) {
  return Vec3(-std::sin(lon_deg * kDeg), std::cos(lon_deg * kDeg), 0);
}
/// Local north: the spin axis minus its radial part, (r x z) x r, normalised.
Vec3 north_of(double lat_deg, double lon_deg) {
  const Vec3 r = radial(lat_deg, lon_deg);
  return r.cross(Vec3(0, 0, 1)).cross(r).normalized();
}

double angle_deg(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)) / kDeg; }

EngineCommand coast(const Vec3& dir) {
  EngineCommand c;
  c.engine_on = false;
  c.thrust_N = 0.0;
  c.dir_mci = dir;
  return c;
}

EngineCommand burn(double thrust_N, const Vec3& dir) {
  EngineCommand c;
  c.engine_on = true;
  c.thrust_N = thrust_N;
  c.dir_mci = dir;
  return c;
}

// ---------------------------------------------------------------- geometry and initial state

void test_latlon(void** /*state*/) {
  const Vec3 x = sil::unit_from_latlon(0, 0), y = sil::unit_from_latlon(0, kPi / 2);
  const Vec3 z = sil::unit_from_latlon(kPi / 2, 1.234);
  NEAR((x - Vec3(1, 0, 0)).norm(), 0.0, 1e-15);
  NEAR((y - Vec3(0, 1, 0)).norm(), 0.0, 1e-15);
  NEAR((z - Vec3(0, 0, 1)).norm(), 0.0, 1e-15);
  NEAR((sil::unit_from_latlon(44.12 * kDeg, -19.51 * kDeg) - radial(44.12, -19.51)).norm(), 0.0,
       1e-15);
  double lat = 0, lon = 0;
  sil::latlon_from_vector(1234.5 * radial(-33.3, 147.25), &lat, &lon);
  NEAR(lat / kDeg, -33.3, 1e-12);
  NEAR(lon / kDeg, 147.25, 1e-12);
}

void test_initial_state(void** /*state*/) {
  const Scenario sc;  // the brief's case
  const PlantState x = sil::initial_state(sc);
  const double rp = 1737013.0 + 15000.0, ra = 1737013.0 + 100000.0;
  // Vis-viva at perilune, written as sqrt(2 GM ra / (rp (rp + ra))).
  const double vp = std::sqrt(2.0 * 4.9028e12 * ra / (rp * (rp + ra)));
  std::printf("   perilune speed %.6f m/s (published contest solution: 1693 m/s)\n", vp);
  NEAR(x.v_mci_mps.norm() / vp - 1.0, 0.0, 1e-9);
  NEAR(x.r_mci_m.norm(), rp, 1e-6);
  const double lat0 = 44.12 - 12.672, lon0 = -19.51;
  NEAR((x.r_mci_m / rp - radial(lat0, lon0)).norm(), 0.0, 1e-12);
  // Horizontal, due north (south to north in the meridian plane), axis opposite to v.
  NEAR((x.v_mci_mps / vp - north_of(lat0, lon0)).norm(), 0.0, 1e-12);
  NEAR(x.v_mci_mps.dot(east_of(lon0)), 0.0, 1e-9);
  NEAR((x.axis_mci + x.v_mci_mps / vp).norm(), 0.0, 1e-12);
  assert_true(x.v_mci_mps.z() > 0);
  assert_true(x.t_s == 0.0 && x.mass_kg == 2400.0 && !x.engine_on && x.thrust_N == 0.0);
  assert_true(x.fuel_used_kg == 0.0);
  const Plant p(sc);
  NEAR((p.state().r_mci_m - x.r_mci_m).norm(), 0.0, 0.0);
  NEAR(p.altitude_m(), 15000.0 + 2641.0, 1e-6);  // above the site's flat terrain
}

// ---------------------------------------------------------------- Kepler orbit

/// Propagates the 15 x 100 km orbit engine-off for one period in `n_steps` equal steps.
void kepler_one_period(int n_steps) {
  Scenario sc;
  sc.site.elevation_m = -19000.0;  // terrain far below the orbit: no touchdown possible
  const double rp = sc.moon.radius_m + 15000.0, ra = sc.moon.radius_m + 100000.0;
  const double a = 0.5 * (rp + ra);
  const double period_s = 2.0 * kPi * std::sqrt(a * a * a / sc.moon.gm_m3ps2);
  const double dt = period_s / n_steps;
  Plant p(sc);
  const PlantState x0 = p.state();
  const double e0 = energy(x0, sc.moon.gm_m3ps2);
  NEAR(e0, -sc.moon.gm_m3ps2 / (2.0 * a), 1e-9 * std::fabs(e0));  // vis-viva energy
  double max_de = 0.0;
  for (int i = 1; i <= n_steps; ++i) {
    p.step(coast(p.state().axis_mci), dt);
    max_de = std::fmax(max_de, std::fabs(energy(p.state(), sc.moon.gm_m3ps2) / e0 - 1.0));
    if (i == n_steps / 2) {  // apolune: opposite to perilune, at ra
      const double apo_err = (p.state().r_mci_m + (ra / rp) * x0.r_mci_m).norm();
      std::printf("   dt %.6f s: half period, apolune position error %.3e m\n", dt, apo_err);
      assert_true(apo_err < 1.0);
    }
  }
  const double closure_m = (p.state().r_mci_m - x0.r_mci_m).norm();
  const double vclosure = (p.state().v_mci_mps - x0.v_mci_mps).norm();
  std::printf("   dt %.6f s (%d steps, period %.3f s): closure %.3e m, %.3e m/s, "
              "max |dE/E| %.3e\n", dt, n_steps, period_s, closure_m, vclosure, max_de);
  assert_true(closure_m < 1.0);
  assert_true(vclosure < 1e-3);
  assert_true(max_de < 1e-9);
  assert_false(p.touchdown().happened);
  NEAR(p.state().mass_kg, 2400.0, 0.0);
  NEAR(p.state().t_s, period_s, 1e-6);
}

void test_kepler_dt_half_second(void** /*state*/) {
  const Scenario sc;
  const double a = sc.moon.radius_m + 57500.0;
  const double period_s = 2.0 * kPi * std::sqrt(a * a * a / sc.moon.gm_m3ps2);
  int n = static_cast<int>(std::lround(period_s / 0.5));
  n += n % 2;  // even, for the half-period check
  kepler_one_period(n);
}

void test_kepler_dt_lockstep(void** /*state*/) {  // the real 0.02 s step (adjusted to fit)
  const Scenario sc;
  const double a = sc.moon.radius_m + 57500.0;
  const double period_s = 2.0 * kPi * std::sqrt(a * a * a / sc.moon.gm_m3ps2);
  int n = static_cast<int>(std::lround(period_s / 0.02));
  n += n % 2;
  kepler_one_period(n);
}

// ---------------------------------------------------------------- engine

void test_engine_full_thrust_10s(void** /*state*/) {
  const Scenario sc;
  Plant p(sc), twin(sc);  // twin coasts: the difference isolates the thrust
  const Vec3 axis = p.state().axis_mci;
  for (int i = 0; i < 500; ++i) {  // 500 x 0.02 s = 10 s
    p.step(burn(7500.0, axis), 0.02);
    twin.step(coast(axis), 0.02);
  }
  const double dm_want = 7500.0 * 10.0 / 2940.0;
  const double m1 = p.state().mass_kg;
  NEAR((2400.0 - m1) / dm_want - 1.0, 0.0, 1e-9);
  NEAR(p.state().fuel_used_kg / dm_want - 1.0, 0.0, 1e-9);
  NEAR(p.state().t_s, 10.0, 1e-12);
  assert_true(p.state().engine_on && p.state().thrust_N == 7500.0);
  // Tsiolkovsky: dv = ve ln(m0/m1) along the (fixed) axis. The two trajectories part by
  // <= 0.5 * 3.2 m/s^2 * t^2 = 160 m, so the gravity-gradient difference (2 GM / r^3 = 1.8e-6
  // 1/s^2) integrates to < 1e-3 m/s over 10 s.
  const Vec3 dv = p.state().v_mci_mps - twin.state().v_mci_mps;
  const double dv_want = 2940.0 * std::log(2400.0 / (2400.0 - dm_want));
  std::printf("   10 s at 7500 N: dm %.12f kg (want %.12f), dv %.6f m/s (Tsiolkovsky %.6f)\n",
              2400.0 - m1, dm_want, dv.norm(), dv_want);
  NEAR((dv - dv_want * axis).norm(), 0.0, 2e-3);
}

void test_engine_limits(void** /*state*/) {
  const Scenario sc;
  struct Case {
    EngineCommand cmd;
    double thrust_want;
  };
  const Vec3 axis = sil::initial_state(sc).axis_mci;
  const double nan = std::nan("");
  const Case cases[] = {
      {burn(100.0, axis), 1500.0},   {burn(-5.0, axis), 1500.0},  {burn(4000.0, axis), 4000.0},
      {burn(1e5, axis), 7500.0},     {coast(axis), 0.0},          {burn(nan, axis), 0.0},
      {burn(INFINITY, axis), 0.0},
  };
  for (const Case& c : cases) {
    Plant p(sc);
    p.step(c.cmd, 0.02);
    NEAR(p.state().thrust_N, c.thrust_want, 0.0);
    assert_true(p.state().engine_on == (c.thrust_want > 0));
    NEAR(2400.0 - p.state().mass_kg, c.thrust_want * 0.02 / 2940.0, 1e-12);
  }
  // Engine off with a thrust commanded: no thrust, exactly no mass change.
  Plant p(sc);
  EngineCommand off = burn(7500.0, axis);
  off.engine_on = false;
  p.step(off, 0.02);
  assert_true(p.state().mass_kg == 2400.0 && p.state().fuel_used_kg == 0.0);
  assert_true(!p.state().engine_on && p.state().thrust_N == 0.0);
}

void test_engine_mass_guard(void** /*state*/) {
  const Scenario sc;
  Plant p(sc);
  PlantState x = p.state();
  x.mass_kg = 1.02;  // 7500 N for 0.02 s burns 0.051 kg: would end below 1 kg
  p.set_state(x);
  p.step(burn(7500.0, x.axis_mci), 0.02);
  assert_true(!p.state().engine_on && p.state().mass_kg == 1.02);
  x.mass_kg = 1.1;  // ends at 1.049 kg: allowed
  p.set_state(x);
  p.step(burn(7500.0, x.axis_mci), 0.02);
  assert_true(p.state().engine_on);
  NEAR(p.state().mass_kg, 1.1 - 7500.0 * 0.02 / 2940.0, 1e-12);
}

// ---------------------------------------------------------------- slew

Plant plant_with_axis(const Vec3& axis) {
  Plant p{Scenario()};
  PlantState x = p.state();
  x.axis_mci = axis;
  p.set_state(x);
  return p;
}

void test_slew_90deg(void** /*state*/) {
  Plant p = plant_with_axis(Vec3(1, 0, 0));
  const Vec3 cmd(0, 5, 0);  // not unit: the plant normalises it
  for (int k = 1; k <= 449; ++k) {  // 10 deg/s x 0.02 s = 0.2 deg per step
    p.step(coast(cmd), 0.02);
    const Vec3 a = p.state().axis_mci;
    NEAR(angle_deg(a, Vec3(1, 0, 0)), 0.2 * k, 1e-9);
    NEAR(angle_deg(a, Vec3(0, 1, 0)), 90.0 - 0.2 * k, 1e-9);
    NEAR(a.z(), 0.0, 1e-15);
    NEAR(a.norm(), 1.0, 1e-15);
  }
  p.step(coast(cmd), 0.02);  // 450 steps: 90 deg (possibly short by rounding, then step 451)
  NEAR(angle_deg(p.state().axis_mci, Vec3(0, 1, 0)), 0.0, 1e-9);
  p.step(coast(cmd), 0.02);
  assert_true(p.state().axis_mci == Vec3(0, 1, 0));
  p.step(coast(cmd), 0.02);  // stays there
  assert_true(p.state().axis_mci == Vec3(0, 1, 0));
}

void test_slew_antiparallel(void** /*state*/) {
  const Vec3 starts[] = {Vec3(0, 0, 1), Vec3(1, 1, 1).normalized(), Vec3(0.3, -0.8, 0.1).normalized()};
  for (const Vec3& a0 : starts) {
    Plant p = plant_with_axis(a0), q = plant_with_axis(a0);
    p.step(coast(-a0), 0.02);
    q.step(coast(-a0), 0.02);
    assert_true(p.state().axis_mci == q.state().axis_mci);  // deterministic
    NEAR(angle_deg(p.state().axis_mci, a0), 0.2, 1e-9);
    NEAR(p.state().axis_mci.norm(), 1.0, 1e-15);
    for (int k = 2; k <= 901; ++k) p.step(coast(-a0), 0.02);  // 180 / 0.2 = 900 steps (+1)
    NEAR(angle_deg(p.state().axis_mci, -a0), 0.0, 1e-12);
  }
  // Nearly antiparallel (1e-14 off): still a finite unit axis moved by 0.2 deg.
  Plant p = plant_with_axis(Vec3(0, 0, 1));
  p.step(coast(Vec3(1e-14, 0, -1)), 0.02);
  assert_true(p.state().axis_mci.allFinite());
  NEAR(angle_deg(p.state().axis_mci, Vec3(0, 0, 1)), 0.2, 1e-9);
}

void test_slew_invalid_command(void** /*state*/) {
  const Vec3 a0 = Vec3(0.2, 0.3, -0.9).normalized();
  const double nan = std::nan("");
  const Vec3 bad[] = {Vec3(nan, 0, 0), Vec3(0, INFINITY, 0), Vec3(0, 0, 0), Vec3(1e-300, 0, 0)};
  for (const Vec3& c : bad) {
    Plant p = plant_with_axis(a0);
    p.step(coast(c), 0.02);
    NEAR((p.state().axis_mci - a0).norm(), 0.0, 1e-15);
  }
}

// ---------------------------------------------------------------- touchdown

/// Radial free fall from rest at r0 to r (closed form): time [s] and speed [m/s].
/// t = sqrt(r0^3 / (2 GM)) (sqrt(x (1 - x)) + asin(sqrt(1 - x))), x = r / r0, 1 - x = h / r0.
void radial_fall(double gm, double r_surface, double h, double* t_s, double* v_mps) {
  const double r0 = r_surface + h;
  const double y = h / r0;  // 1 - x
  *t_s = std::sqrt(r0 * r0 * r0 / (2.0 * gm)) * (std::sqrt((1.0 - y) * y) + std::asin(std::sqrt(y)));
  *v_mps = std::sqrt(2.0 * gm * h / (r_surface * r0));  // energy: 2 GM (1/r - 1/r0)
}

/// Plant at rest `h_m` above the brief's site, axis `axis`.
Plant plant_above_site(double h_m, const Vec3& v, const Vec3& axis, const Scenario& sc) {
  Plant p(sc);
  PlantState x = p.state();
  x.r_mci_m = (sc.moon.radius_m + sc.site.elevation_m + h_m) * radial(sc.site.lat_deg, sc.site.lon_deg);
  x.v_mci_mps = v;
  x.axis_mci = axis;
  p.set_state(x);
  return p;
}

int steps_to_touchdown(Plant& p, const EngineCommand& cmd, double dt, int max_steps) {
  for (int i = 1; i <= max_steps; ++i) {
    p.step(cmd, dt);
    if (p.touchdown().happened) return i;
  }
  return -1;
}

void test_touchdown_free_fall(void** /*state*/) {
  Scenario sc;
  sc.moon.rotation_rate_radps = 0.0;  // the problem's non-rotating Moon: the closed forms below
  const double rs = sc.moon.radius_m + sc.site.elevation_m;
  const Vec3 up = radial(sc.site.lat_deg, sc.site.lon_deg);
  Plant p = plant_above_site(4.0, Vec3::Zero(), up, sc);
  const int n = steps_to_touchdown(p, coast(up), 0.02, 1000);
  assert_true(n > 0);
  double t_want = 0, v_want = 0;
  radial_fall(sc.moon.gm_m3ps2, rs, 4.0, &t_want, &v_want);
  const double g = sc.moon.gm_m3ps2 / (rs * rs);
  const auto& td = p.touchdown();
  std::printf("   free fall 4 m: t %.12f s (closed form %.12f, constant-g %.12f), "
              "v %.12f m/s (want %.12f)\n", td.t_s, t_want, std::sqrt(8.0 / g), td.vertical_speed_mps,
              v_want);
  NEAR(td.t_s, t_want, 1e-6);
  NEAR(td.vertical_speed_mps, v_want, 1e-6);
  NEAR(td.horizontal_speed_mps, 0.0, 1e-9);
  NEAR(td.tilt_deg, 0.0, 1e-9);
  NEAR(td.r_mci_m.norm(), rs, 1e-6);
  NEAR(td.lat_deg, 44.12, 1e-9);
  NEAR(td.lon_deg, -19.51, 1e-9);
  NEAR(td.mass_kg, 2400.0, 0.0);
  NEAR((td.v_mci_mps + v_want * up).norm(), 0.0, 1e-6);
  assert_int_equal(n, static_cast<int>(std::ceil(t_want / 0.02)));
  // Frozen: later steps (even with the engine commanded) only advance time.
  const PlantState x1 = p.state();
  NEAR(x1.t_s, n * 0.02, 1e-12);
  NEAR(x1.v_mci_mps.norm(), 0.0, 0.0);
  NEAR(p.altitude_m(), 0.0, 1e-6);
  for (int i = 0; i < 50; ++i) p.step(burn(7500.0, Vec3(1, 0, 0)), 0.02);
  assert_true(p.state().r_mci_m == x1.r_mci_m && p.state().v_mci_mps == Vec3::Zero());
  assert_true(p.state().mass_kg == x1.mass_kg && p.state().fuel_used_kg == x1.fuel_used_kg);
  assert_true(p.state().axis_mci == x1.axis_mci && !p.state().engine_on);
  NEAR(p.state().t_s, (n + 50) * 0.02, 1e-9);
  NEAR(p.touchdown().t_s, t_want, 1e-6);
}

void test_touchdown_tilt_and_drift(void** /*state*/) {
  Scenario sc;
  sc.moon.rotation_rate_radps = 0.0;  // the problem's non-rotating Moon
  const double rs = sc.moon.radius_m + sc.site.elevation_m;
  const Vec3 up = radial(sc.site.lat_deg, sc.site.lon_deg), east = east_of(sc.site.lon_deg);
  const Vec3 axis = std::cos(5.0 * kDeg) * up + std::sin(5.0 * kDeg) * east;  // 5 deg east
  double t_want = 0, v_want = 0;
  radial_fall(sc.moon.gm_m3ps2, rs, 4.0, &t_want, &v_want);
  // Vertical drop: the contact normal is the start normal, the tilt exactly 5 deg.
  Plant p = plant_above_site(4.0, Vec3::Zero(), axis, sc);
  assert_true(steps_to_touchdown(p, coast(axis), 0.02, 1000) > 0);
  NEAR(p.touchdown().tilt_deg, 5.0, 1e-9);
  // Drifting 2 m/s east: the inertial axis is held, the local normal turns east by the central
  // angle travelled, 2 m/s * t / r (r within 4 m of rs: 3e-10 deg), so the tilt drops by it.
  Plant q = plant_above_site(4.0, 2.0 * east, axis, sc);
  assert_true(steps_to_touchdown(q, coast(axis), 0.02, 1000) > 0);
  const auto& td = q.touchdown();
  const double travel_deg = 2.0 * t_want / rs / kDeg;
  std::printf("   drift 2 m/s east: tilt %.12f deg (want %.12f), horizontal %.9f m/s, "
              "vertical %.9f m/s\n", td.tilt_deg, 5.0 - travel_deg, td.horizontal_speed_mps,
              td.vertical_speed_mps);
  NEAR(td.tilt_deg, 5.0 - travel_deg, 1e-8);
  // The local vertical turns by 2.6e-6 rad on the way: mixes < 1e-5 m/s between the components.
  NEAR(td.horizontal_speed_mps, 2.0, 1e-4);
  NEAR(td.vertical_speed_mps, v_want, 1e-4);
  NEAR(td.t_s, t_want, 1e-5);
  NEAR(td.lat_deg, 44.12, 1e-7);  // 1e-7 deg = 3 mm
  NEAR(td.lon_deg, -19.51 + 2.0 * td.t_s / (rs * std::cos(44.12 * kDeg)) / kDeg, 1e-7);
}

/// Independent reference for a powered vertical drop: 1-D radial motion with thrust up,
/// h'' = -GM/(rs + h)^2 + F/m(t), m = m0 - F t / ve, by velocity Verlet at 1e-5 s on the height
/// h (not on r ~ 1.7e6 m, whose rounding would swallow the 0.5 a dt^2 terms), contact by linear
/// interpolation. Global error O(dt^2) ~ 1e-10. (scipy DOP853 at rtol 2e-14 gives
/// t = 2.8217139453 s, v = 2.8349833912 m/s for this case.)
void powered_drop_reference(double gm, double rs, double h0, double f, double m0, double ve,
                            double* t_s, double* v_mps) {
  const double dt = 1e-5;
  double h = h0, v = 0, t = 0;
  auto acc = [&](double hh, double tt) {
    return -gm / ((rs + hh) * (rs + hh)) + f / (m0 - f * tt / ve);
  };
  double a = acc(h, t);
  for (long i = 1;; ++i) {
    const double h1 = h + v * dt + 0.5 * a * dt * dt;
    const double a1 = acc(h1, i * dt);
    const double v1 = v + 0.5 * (a + a1) * dt;
    if (h1 <= 0.0) {
      const double frac = h / (h - h1);
      *t_s = t + frac * dt;
      *v_mps = -(v + frac * (v1 - v));
      return;
    }
    h = h1, v = v1, a = a1, t = i * dt;
  }
}

void test_touchdown_powered_partial_step(void** /*state*/) {
  const Scenario sc;
  const double rs = sc.moon.radius_m + sc.site.elevation_m;
  const Vec3 up = radial(sc.site.lat_deg, sc.site.lon_deg);
  Plant p = plant_above_site(4.0, Vec3::Zero(), up, sc);
  const int n = steps_to_touchdown(p, burn(1500.0, up), 0.02, 1000);  // 0.625 of 1.63 m/s^2
  assert_true(n > 0);
  double t_want = 0, v_want = 0;
  powered_drop_reference(sc.moon.gm_m3ps2, rs, 4.0, 1500.0, 2400.0, 2940.0, &t_want, &v_want);
  const auto& td = p.touchdown();
  std::printf("   powered drop 4 m at 1500 N: t %.9f s (ref %.9f), v %.9f m/s (ref %.9f)\n",
              td.t_s, t_want, td.vertical_speed_mps, v_want);
  NEAR(td.t_s, t_want, 1e-6);
  NEAR(td.vertical_speed_mps, v_want, 1e-6);
  const double fuel_want = 1500.0 / 2940.0 * td.t_s;  // burned up to contact, not to step end
  NEAR(p.state().fuel_used_kg / fuel_want - 1.0, 0.0, 1e-9);
  NEAR(td.mass_kg, 2400.0 - fuel_want, 1e-9);
  NEAR(p.state().mass_kg, td.mass_kg, 0.0);
}

void test_touchdown_starting_on_ground(void** /*state*/) {
  const Scenario sc;
  const Vec3 up = radial(sc.site.lat_deg, sc.site.lon_deg);
  Plant p = plant_above_site(-0.5, Vec3(0, 0, -1), up, sc);  // set below the surface
  p.step(coast(up), 0.02);
  assert_true(p.touchdown().happened);
  NEAR(p.touchdown().t_s, 0.0, 0.0);
  NEAR(p.altitude_m(), 0.0, 1e-6);
  NEAR(p.state().t_s, 0.02, 0.0);
}

// ---------------------------------------------------------------- sensors

Scenario sensor_scenario(unsigned long long seed, double ps, double vs, double as) {
  Scenario sc;
  sc.sensors.seed = seed;
  sc.sensors.pos_sigma_m = ps;
  sc.sensors.vel_sigma_mps = vs;
  sc.sensors.alt_sigma_m = as;
  return sc;
}

PlantState truth_at(double alt_m, const Scenario& sc) {
  PlantState x;
  x.t_s = 12.5;
  x.r_mci_m = (sc.moon.radius_m + sc.site.elevation_m + alt_m) * radial(33.0, -20.0);
  x.v_mci_mps = Vec3(100.0, -50.0, 1600.0);
  x.mass_kg = 2000.0;
  return x;
}

bool same(const NavMeasurement& a, const NavMeasurement& b) {
  return a.r_mci_m == b.r_mci_m && a.v_mci_mps == b.v_mci_mps && a.altimeter_m == b.altimeter_m &&
         a.altimeter_valid == b.altimeter_valid && a.nav_valid == b.nav_valid && a.t_s == b.t_s;
}

void test_sensor_known_answer(void** /*state*/) {
  // SplitMix64 seeded with 0: published outputs 0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4,
  // 0x06C45D188009454F, 0xF88BB8A8724C81EC. Box-Muller on them as documented in sensors.cpp.
  const Scenario sc = sensor_scenario(0, 1.0, 0.0, 0.0);
  const sil::Terrain terrain(sc);
  NavSensor s(sc);
  PlantState x;  // truth at the origin: the measurement is the noise itself
  const NavMeasurement m = s.measure(x, terrain);
  const uint64_t w[4] = {0xE220A8397B1DCDAFULL, 0x6E789E6AA1B965F4ULL, 0x06C45D188009454FULL,
                         0xF88BB8A8724C81ECULL};
  const double p53 = 9007199254740992.0;
  auto pair = [&](uint64_t a, uint64_t b, double* z0, double* z1) {
    const double u1 = static_cast<double>((a >> 11) + 1) / p53, u2 = static_cast<double>(b >> 11) / p53;
    *z0 = std::sqrt(-2 * std::log(u1)) * std::cos(2 * kPi * u2);
    *z1 = std::sqrt(-2 * std::log(u1)) * std::sin(2 * kPi * u2);
  };
  double z0, z1, z2, z3;
  pair(w[0], w[1], &z0, &z1);
  pair(w[2], w[3], &z2, &z3);
  std::printf("   seed 0 first Gaussians: %.15f %.15f %.15f\n", z0, z1, z2);
  NEAR(m.r_mci_m.x(), z0, 1e-12);
  NEAR(m.r_mci_m.y(), z1, 1e-12);
  NEAR(m.r_mci_m.z(), z2, 1e-12);
}

void test_sensor_reproducible(void** /*state*/) {
  const Scenario sc = sensor_scenario(7, 0.5, 0.01, 0.1);
  const sil::Terrain terrain(sc);
  NavSensor a(sc), b(sc), c(sensor_scenario(8, 0.5, 0.01, 0.1));
  const PlantState x = truth_at(1000.0, sc);
  bool differ = false;
  for (int i = 0; i < 1000; ++i) {
    const NavMeasurement ma = a.measure(x, terrain), mb = b.measure(x, terrain);
    assert_true(same(ma, mb));
    differ = differ || !same(ma, c.measure(x, terrain));
  }
  assert_true(differ);
  // The stream does not depend on validity: one call above, one below the altimeter range.
  NavSensor hi(sc), lo(sc);
  const NavMeasurement mh = hi.measure(truth_at(30000.0, sc), terrain);
  const NavMeasurement ml = lo.measure(truth_at(10.0, sc), terrain);
  assert_true(!mh.altimeter_valid && ml.altimeter_valid);
  assert_true(same(hi.measure(x, terrain), lo.measure(x, terrain)));
}

/// Checks mean, standard deviation, the 1-sigma fraction and the lag-1 correlation of samples
/// of N(0, sigma^2), each to 5 standard errors.
void check_gaussian(const std::vector<double>& z, double sigma, const char* what) {
  const double n = static_cast<double>(z.size());
  double s1 = 0, s2 = 0, in1 = 0, lag = 0;
  for (size_t i = 0; i < z.size(); ++i) {
    s1 += z[i];
    s2 += z[i] * z[i];
    in1 += std::fabs(z[i]) < sigma ? 1 : 0;
    if (i > 0) lag += z[i] * z[i - 1];
  }
  const double mean = s1 / n, sd = std::sqrt(s2 / n - mean * mean);
  const double p1 = 0.682689492137086;  // P(|z| < 1)
  std::printf("   %s: n %.0f mean %.4g (sigma %.4g) std/sigma %.5f, P(|z|<sigma) %.4f, lag-1 %.4f\n",
              what, n, mean, sigma, sd / sigma, in1 / n, lag / (n * sigma * sigma));
  NEAR(mean, 0.0, 5.0 * sigma / std::sqrt(n));
  NEAR(sd / sigma, 1.0, 5.0 / std::sqrt(2.0 * n));
  NEAR(in1 / n, p1, 5.0 * std::sqrt(p1 * (1 - p1) / n));
  NEAR(lag / (n * sigma * sigma), 0.0, 5.0 / std::sqrt(n));
}

void test_sensor_statistics(void** /*state*/) {
  const Scenario sc = sensor_scenario(1, 2.0, 0.3, 0.5);
  const sil::Terrain terrain(sc);
  NavSensor s(sc);
  const PlantState x = truth_at(1000.0, sc);
  const double alt_true = x.r_mci_m.norm() - (sc.moon.radius_m + sc.site.elevation_m);
  std::vector<double> pos, vel, alt;
  for (int i = 0; i < 20000; ++i) {
    const NavMeasurement m = s.measure(x, terrain);
    for (int k = 0; k < 3; ++k) {
      pos.push_back(m.r_mci_m[k] - x.r_mci_m[k]);
      vel.push_back(m.v_mci_mps[k] - x.v_mci_mps[k]);
    }
    alt.push_back(m.altimeter_m - alt_true);
    assert_true(m.nav_valid && m.altimeter_valid);
  }
  check_gaussian(pos, 2.0, "position");
  check_gaussian(vel, 0.3, "velocity");
  check_gaussian(alt, 0.5, "altimeter");
}

void test_sensor_bias_and_truth(void** /*state*/) {
  Scenario sc = sensor_scenario(3, 0.0, 0.0, 0.0);
  const sil::Terrain terrain(sc);
  const PlantState x = truth_at(1000.0, sc);
  const double alt_true = x.r_mci_m.norm() - (sc.moon.radius_m + sc.site.elevation_m);
  NavSensor exact(sc);
  const NavMeasurement m0 = exact.measure(x, terrain);
  assert_true(m0.r_mci_m == x.r_mci_m && m0.v_mci_mps == x.v_mci_mps);
  NEAR(m0.altimeter_m, alt_true, 1e-9);
  NEAR(m0.t_s, 12.5, 0.0);
  sc.sensors.pos_bias_m = 3.0;
  sc.sensors.vel_bias_mps = -0.25;
  sc.sensors.alt_bias_m = 1.5;
  NavSensor biased(sc);
  const NavMeasurement m1 = biased.measure(x, terrain);
  for (int k = 0; k < 3; ++k) {
    NEAR(m1.r_mci_m[k], x.r_mci_m[k] + 3.0, 1e-9);
    NEAR(m1.v_mci_mps[k], x.v_mci_mps[k] - 0.25, 1e-12);
  }
  NEAR(m1.altimeter_m, alt_true + 1.5, 1e-9);
  // Altimeter validity against the 20 km range (truth altitude, not the biased reading).
  assert_true(biased.measure(truth_at(19999.0, sc), terrain).altimeter_valid);
  assert_false(biased.measure(truth_at(20001.0, sc), terrain).altimeter_valid);
  assert_true(biased.measure(truth_at(20001.0, sc), terrain).nav_valid);
}

// ---------------------------------------------------------------- scenario files

void test_default_toml(void** /*state*/) {
  const Scenario d;  // struct defaults
  const Scenario s = sil::load_scenario(repo_path("sil/scenarios/default.toml"));
  assert_true(s.name == "default");
  assert_true(s.moon.radius_m == d.moon.radius_m && s.moon.gm_m3ps2 == d.moon.gm_m3ps2);
  assert_true(s.site.lat_deg == d.site.lat_deg && s.site.lon_deg == d.site.lon_deg);
  assert_true(s.site.elevation_m == d.site.elevation_m);
  assert_true(s.orbit.perilune_alt_m == d.orbit.perilune_alt_m);
  assert_true(s.orbit.apolune_alt_m == d.orbit.apolune_alt_m);
  assert_true(s.orbit.downrange_deg == d.orbit.downrange_deg);
  assert_true(s.vehicle.mass_kg == d.vehicle.mass_kg);
  assert_true(s.vehicle.exhaust_vel_mps == d.vehicle.exhaust_vel_mps);
  assert_true(s.vehicle.thrust_min_N == d.vehicle.thrust_min_N);
  assert_true(s.vehicle.thrust_max_N == d.vehicle.thrust_max_N);
  assert_true(s.vehicle.slew_rate_dps == d.vehicle.slew_rate_dps);
  assert_true(s.sim.dt_s == d.sim.dt_s && s.sim.t_max_s == d.sim.t_max_s);
  assert_true(s.sensors.alt_max_range_m == d.sensors.alt_max_range_m);
  // The brief's numbers, literally (the defaults could drift too).
  assert_true(s.moon.radius_m == 1737013.0 && s.moon.gm_m3ps2 == 4.9028e12);
  assert_true(s.site.lat_deg == 44.12 && s.site.lon_deg == -19.51 && s.site.elevation_m == -2641.0);
  assert_true(s.vehicle.mass_kg == 2400.0 && s.vehicle.exhaust_vel_mps == 2940.0);
  assert_true(s.vehicle.thrust_min_N == 1500.0 && s.vehicle.thrust_max_N == 7500.0);
  // Where the file deliberately differs from the struct defaults: noise and the scripted hazard.
  assert_true(s.sensors.seed == 1 && s.sensors.pos_sigma_m == 0.5);
  assert_true(s.sensors.vel_sigma_mps == 0.01 && s.sensors.alt_sigma_m == 0.1);
  assert_true(s.sensors.pos_bias_m == 0 && s.sensors.vel_bias_mps == 0 && s.sensors.alt_bias_m == 0);
  assert_true(s.hazard.coarse_east_m == 300.0 && s.hazard.coarse_north_m == -200.0);
  assert_true(s.hazard.coarse_latency_s == 2.0);
  assert_true(s.hazard.fine_east_m == 4.0 && s.hazard.fine_north_m == 3.0);
  assert_true(s.hazard.fine_latency_s == 1.0);
}

void test_west_light_toml(void** /*state*/) {
  const Scenario s = sil::load_scenario(repo_path("sil/scenarios/west_light.toml"));
  assert_true(s.name == "west_light");
  assert_true(s.site.lat_deg == 30.0 && s.site.lon_deg == -40.0 && s.site.elevation_m == -1500.0);
  assert_true(s.vehicle.mass_kg == 2300.0 && s.sensors.seed == 2);
  assert_true(s.hazard.coarse_east_m != 300.0);
  const Plant p(s);  // usable as is
  NEAR(p.state().mass_kg, 2300.0, 0.0);
  double lat = 0, lon = 0;
  sil::latlon_from_vector(p.state().r_mci_m, &lat, &lon);
  // the run starts orbit.coast_s = 20 s before the perilune (issue 13): ~20 x 1692 m/s back along the meridian
  assert_true(s.orbit.coast_s == 20.0);
  NEAR(lat / kDeg, 30.0 - 12.672 - (20.0 * 1692.5 / (s.moon.radius_m + 15000.0)) / kDeg, 2e-3);
  NEAR(lon / kDeg, -40.0, 1e-9);
  Scenario at_perilune = s;
  at_perilune.orbit.coast_s = 0.0;
  const Plant q(at_perilune);
  sil::latlon_from_vector(q.state().r_mci_m, &lat, &lon);
  NEAR(lat / kDeg, 30.0 - 12.672, 1e-9);
  NEAR(lon / kDeg, -40.0, 1e-9);
  // flown forward over the coast (engine off), the start reaches the perilune
  Plant fwd(s);
  for (int i = 0; i < 1000; ++i) fwd.step(sil::EngineCommand{}, 0.02);
  NEAR((fwd.state().r_mci_m - q.state().r_mci_m).norm(), 0.0, 1e-3);
}

void test_scenario_syntax(void** /*state*/) {
  const std::string path = temp_file(
      "# header comment\n"
      "name = \"odd # name \\\"q\\\"\"   # trailing comment\n"
      "\n"
      "[ moon ]   # spaced header\n"
      "  radius_m=1.737013e6\r\n"
      "gm_m3ps2 = 4902800000000\n"
      "[sensors]\n"
      "seed = 18446744073709551615\n"
      "pos_bias_m = -2.5E-1\n"
      "[vehicle]\n"
      "mass_kg = +2000\n");
  const Scenario s = sil::load_scenario(path);
  unlink(path.c_str());
  assert_true(s.name == "odd # name \"q\"");
  assert_true(s.moon.radius_m == 1737013.0 && s.moon.gm_m3ps2 == 4.9028e12);
  assert_true(s.sensors.seed == 18446744073709551615ULL && s.sensors.pos_bias_m == -0.25);
  assert_true(s.vehicle.mass_kg == 2000.0);
  assert_true(s.vehicle.thrust_max_N == 7500.0 && s.sim.dt_s == 0.02);  // missing keys: defaults
}

void test_scenario_errors(void** /*state*/) {
  struct Case {
    const char* text;
    int line;
    const char* fragment;
  };
  const Case cases[] = {
      {"[vehicle]\nmass_kg = 2400\nmas_kg = 1\n", 3, "unknown key"},
      {"# c\n[vehicles]\n", 2, "unknown section"},
      {"[moon]\nradius_m = 1.2.3\n", 2, "bad number"},
      {"[moon]\nradius_m = 12abc\n", 2, "bad number"},
      {"[vehicle]\nmass_kg = 2400 kg\n", 2, "bad number"},
      {"[vehicle]\nmass_kg = 0x10\n", 2, "bad number"},
      {"[vehicle]\n\nmass_kg = nan\n", 3, "non-finite"},
      {"[vehicle]\nmass_kg = -inf\n", 2, "non-finite"},
      {"[vehicle]\nmass_kg = 1e999\n", 2, "non-finite"},
      {"[sim]\ndt_s = 0.02\nt_max_s = 10\ndt_s = 0.01\n", 4, "duplicate key"},
      {"[sim]\n[moon]\n[sim]\n", 3, "duplicate section"},
      {"[sim]\ndt_s 0.02\n", 2, "malformed"},
      {"[sim\n", 1, "malformed section"},
      {"[sim] x\n", 1, "unexpected text"},
      {"[sim]\ndt_s =\n", 2, "missing value"},
      {"[sim]\n= 3\n", 2, "malformed key"},
      {"[vehicle]\nmass_kg = \"heavy\"\n", 2, "expects a number"},
      {"[vehicle]\nmass_kg = true\n", 2, "expects a number"},
      {"name = 5\n", 1, "expects a string"},
      {"name = \"abc\n", 1, "unterminated string"},
      {"name = \"abc\" x\n", 1, "unexpected text"},
      {"[sensors]\nseed = -1\n", 2, "non-negative integer"},
      {"[sensors]\nseed = 1.5\n", 2, "non-negative integer"},
      {"[sensors]\nseed = 99999999999999999999\n", 2, "out of range"},
      {"radius_m = 1\n", 1, "unknown key"},  // a section key at the top level
      // Range checks, reported at the line of the offending key.
      {"[vehicle]\nthrust_min_N = 8000\n", 2, "vehicle.thrust_min_N"},
      {"[vehicle]\nthrust_max_N = 1000\n", 2, "vehicle.thrust_min_N"},
      {"[vehicle]\nmass_kg = 0\n", 2, "vehicle.mass_kg"},
      {"[vehicle]\n\nexhaust_vel_mps = -1\n", 3, "vehicle.exhaust_vel_mps"},
      {"[vehicle]\nslew_rate_dps = 0\n", 2, "vehicle.slew_rate_dps"},
      {"[orbit]\napolune_alt_m = 1000\n", 2, "orbit.apolune_alt_m"},
      {"[orbit]\nperilune_alt_m = 0\n", 2, "orbit.perilune_alt_m"},
      {"[orbit]\ndownrange_deg = 90\n", 2, "orbit.downrange_deg"},
      {"[moon]\nradius_m = -1\n", 2, "moon.radius_m"},
      {"[moon]\ngm_m3ps2 = 0\n", 2, "moon.gm_m3ps2"},
      {"[site]\nlat_deg = 90.5\n", 2, "site.lat_deg"},
      {"[site]\nlon_deg = -181\n", 2, "site.lon_deg"},
      {"[site]\nelevation_m = 20001\n", 2, "site.elevation_m"},
      {"[sim]\ndt_s = 1.5\n", 2, "sim.dt_s"},
      {"[sim]\ndt_s = 0\n", 2, "sim.dt_s"},
      {"[sim]\nt_max_s = 0\n", 2, "sim.t_max_s"},
      {"[sensors]\npos_sigma_m = -0.1\n", 2, "sensors.pos_sigma_m"},
      {"[sensors]\nalt_max_range_m = -1\n", 2, "sensors.alt_max_range_m"},
      {"[hazard]\nfine_latency_s = -1\n", 2, "hazard.fine_latency_s"},
  };
  for (const Case& c : cases) {
    const std::string path = temp_file(c.text);
    const std::string msg = thrown_message([&] { sil::load_scenario(path); });
    unlink(path.c_str());
    const std::string where = path + ":" + std::to_string(c.line) + ": ";
    if (msg.rfind(where, 0) != 0 || !contains(msg, c.fragment)) {
      print_error("case %s: message '%s', want prefix '%s' and '%s'\n", c.text, msg.c_str(),
                  where.c_str(), c.fragment);
      fail();
    }
  }
  const std::string missing = "/tmp/test_plant_no_such_file.toml";
  const std::string msg = thrown_message([&] { sil::load_scenario(missing); });
  assert_true(msg.rfind(missing + ":0: cannot open", 0) == 0);
  const std::string dir_msg = thrown_message([&] { sil::load_scenario("/tmp"); });
  assert_true(dir_msg.rfind("/tmp:0: cannot open", 0) == 0);
}

void test_validate_scenario(void** /*state*/) {
  sil::validate_scenario(Scenario());  // the defaults are valid
  struct Case {
    std::function<void(Scenario&)> edit;
    const char* key;
  };
  const double nan = std::nan("");
  const Case cases[] = {
      {[](Scenario& s) { s.vehicle.thrust_min_N = 0; }, "vehicle.thrust_min_N"},
      {[](Scenario& s) { s.vehicle.thrust_max_N = 1000; }, "vehicle.thrust_min_N"},
      {[&](Scenario& s) { s.vehicle.mass_kg = nan; }, "vehicle.mass_kg"},
      {[](Scenario& s) { s.sim.dt_s = -0.02; }, "sim.dt_s"},
      {[&](Scenario& s) { s.sensors.pos_bias_m = nan; }, "sensors.pos_bias_m"},
      {[&](Scenario& s) { s.hazard.coarse_east_m = INFINITY; }, "hazard.coarse_east_m"},
      {[](Scenario& s) { s.sensors.vel_sigma_mps = -1; }, "sensors.vel_sigma_mps"},
      {[](Scenario& s) { s.hazard.coarse_latency_s = -1; }, "hazard.coarse_latency_s"},
      {[](Scenario& s) { s.orbit.downrange_deg = -1; }, "orbit.downrange_deg"},
  };
  for (const Case& c : cases) {
    Scenario s;
    c.edit(s);
    const std::string msg = thrown_message([&] { sil::validate_scenario(s); });
    if (!contains(msg, c.key)) {
      print_error("message '%s' does not name %s\n", msg.c_str(), c.key);
      fail();
    }
    thrown_message([&] { Plant p(s); });  // the plant refuses it too
  }
}

// ---------------------------------------------------------------- truth dispersions

/// One 0.02 s step from the same state, nominal and dispersed: velocity change, mass change.
void dispersed_step(const Scenario& nominal, const Scenario& dispersed, const EngineCommand& cmd, Vec3* dv_nom,
                    Vec3* dv_disp, double* dm_nom, double* dm_disp) {
  Plant a(nominal), b(dispersed);
  PlantState x = a.state();
  b.set_state(x);
  Plant coast_a(nominal);
  coast_a.set_state(x);
  a.step(cmd, 0.02);
  b.step(cmd, 0.02);
  coast_a.step(coast(cmd.dir_mci), 0.02);
  *dv_nom = a.state().v_mci_mps - coast_a.state().v_mci_mps;   // thrust part only
  *dv_disp = b.state().v_mci_mps - coast_a.state().v_mci_mps;
  *dm_nom = x.mass_kg - a.state().mass_kg;
  *dm_disp = x.mass_kg - b.state().mass_kg;
}

void test_dispersion_thrust_and_ve(void** /*state*/) {
  const Scenario nominal;
  const Vec3 axis = sil::initial_state(nominal).axis_mci;
  Scenario d = nominal;
  d.dispersion.thrust_scale = 1.05;
  Vec3 dvn, dvd;
  double dmn = 0, dmd = 0;
  dispersed_step(nominal, d, burn(5000.0, axis), &dvn, &dvd, &dmn, &dmd);
  std::printf("   thrust_scale 1.05: dv ratio %.9f, dm %.9f kg (want %.9f)\n", dvd.norm() / dvn.norm(), dmd,
              1.05 * 5000.0 / 2940.0 * 0.02);
  NEAR(dvd.norm() / dvn.norm(), 1.05, 2e-6);  // the mass falls 5 % faster within the step: 1e-6
  NEAR(dmd, 1.05 * 5000.0 / 2940.0 * 0.02, 1e-12);  // mass flow = true thrust / ve
  NEAR(angle_deg(dvd, axis), 0.0, 1e-6);
  // The limits apply to the command: 7500 N commanded gives 7875 N true.
  Plant p(d);
  p.step(burn(9000.0, axis), 0.02);
  NEAR(p.state().thrust_N, 7875.0, 1e-9);
  // exhaust_vel_scale: the same thrust, more propellant.
  Scenario e = nominal;
  e.dispersion.exhaust_vel_scale = 0.98;
  dispersed_step(nominal, e, burn(5000.0, axis), &dvn, &dvd, &dmn, &dmd);
  NEAR(dmd, 5000.0 / (2940.0 * 0.98) * 0.02, 1e-12);
  NEAR(dvd.norm() / dvn.norm(), 1.0, 1e-6);
}

void test_dispersion_misalignment(void** /*state*/) {
  const Scenario nominal;
  const Vec3 axis = sil::initial_state(nominal).axis_mci;  // horizontal, due south
  const sil::SiteFrame fr(nominal);
  for (double az : {0.0, 90.0, 200.0}) {
    Scenario d = nominal;
    d.dispersion.thrust_dir_error_deg = 2.0;
    d.dispersion.thrust_dir_azimuth_deg = az;
    Vec3 dvn, dvd;
    double dmn = 0, dmd = 0;
    dispersed_step(nominal, d, burn(6000.0, axis), &dvn, &dvd, &dmn, &dmd);
    NEAR(angle_deg(dvd, axis), 2.0, 1e-5);
    NEAR(dvd.norm() / dvn.norm(), 1.0, 1e-6);
    // Body frame: y = site east made perpendicular to the axis, z = axis x y.
    const Vec3 y = (fr.east - fr.east.dot(axis) * axis).normalized(), z = axis.cross(y);
    const Vec3 lateral = (dvd - dvd.dot(axis) * axis).normalized();
    NEAR(lateral.dot(y), std::cos(az * kDeg), 1e-4);
    NEAR(lateral.dot(z), std::sin(az * kDeg), 1e-4);
  }
  // Unset azimuth: drawn from the seed (deterministic, differs between seeds).
  Scenario s1 = nominal, s2 = nominal;
  s1.dispersion.thrust_dir_error_deg = s2.dispersion.thrust_dir_error_deg = 1.0;
  s2.dispersion.seed = 99;
  assert_true(sil::misalignment_azimuth_rad(s1) == sil::misalignment_azimuth_rad(s1));
  assert_true(sil::misalignment_azimuth_rad(s1) != sil::misalignment_azimuth_rad(s2));
  // Zero error: the axis itself, bit for bit.
  assert_true(sil::misaligned_thrust_direction(axis, fr.east, 0.0, 1.0) == axis);
}

void test_dispersion_initial_state(void** /*state*/) {
  Scenario d;
  d.dispersion.mass_offset_kg = -30.0;
  d.dispersion.initial_position_error_m = {{10.0, -20.0, 5.0}};
  d.dispersion.initial_velocity_error_mps = {{0.1, 0.2, -0.3}};
  const PlantState x0 = sil::initial_state(d), x = sil::dispersed_initial_state(d);
  const Vec3 up = x0.r_mci_m.normalized(), east = Vec3(0, 0, 1).cross(up).normalized(), north = up.cross(east);
  const Vec3 dr = x.r_mci_m - x0.r_mci_m, dv = x.v_mci_mps - x0.v_mci_mps;
  NEAR(dr.dot(east), 10.0, 1e-6);
  NEAR(dr.dot(north), -20.0, 1e-6);
  NEAR(dr.dot(up), 5.0, 1e-6);
  NEAR(dv.dot(east), 0.1, 1e-9);
  NEAR(dv.dot(north), 0.2, 1e-9);
  NEAR(dv.dot(up), -0.3, 1e-9);
  NEAR(x.mass_kg, 2370.0, 0.0);
  const Plant p(d);
  assert_true(p.state().r_mci_m == x.r_mci_m && p.state().mass_kg == 2370.0);
  // Sigmas: seeded draws, reproducible; the nominal state without any dispersion, bit for bit.
  Scenario s;
  s.dispersion.initial_position_sigma_m = 100.0;
  s.dispersion.initial_velocity_sigma_mps = 1.0;
  const PlantState a = sil::dispersed_initial_state(s), b = sil::dispersed_initial_state(s);
  assert_true(a.r_mci_m == b.r_mci_m && a.v_mci_mps == b.v_mci_mps);
  const double off = (a.r_mci_m - sil::initial_state(s).r_mci_m).norm();
  assert_true(off > 1.0 && off < 600.0);  // |N(0, 100 I3)|: > 1 m and < 6 sigma
  s.dispersion.seed = 2;
  assert_true(sil::dispersed_initial_state(s).r_mci_m != a.r_mci_m);
  const Scenario none;
  assert_true(sil::dispersed_initial_state(none).r_mci_m == sil::initial_state(none).r_mci_m);
}

void test_dispersion_scenario(void** /*state*/) {
  const std::string path = temp_file(
      "[dispersion]\nseed = 5\nthrust_scale = 1.01\nexhaust_vel_scale = 0.99\nmass_offset_kg = 12.5\n"
      "thrust_dir_error_deg = 0.5\nthrust_dir_azimuth_deg = 45\n"
      "initial_position_error_m = [100, -50.5, 2e1]   # east, north, up\n"
      "initial_position_sigma_m = 30\ninitial_velocity_error_mps = [0, 0.5, -1]\ninitial_velocity_sigma_mps = 0.2\n");
  const Scenario s = sil::load_scenario(path);
  unlink(path.c_str());
  const auto& d = s.dispersion;
  assert_true(d.seed == 5 && d.thrust_scale == 1.01 && d.exhaust_vel_scale == 0.99 && d.mass_offset_kg == 12.5);
  assert_true(d.thrust_dir_error_deg == 0.5 && d.thrust_dir_azimuth_deg == 45.0);
  assert_true(d.initial_position_error_m[0] == 100.0 && d.initial_position_error_m[1] == -50.5 &&
              d.initial_position_error_m[2] == 20.0);
  assert_true(d.initial_velocity_error_mps[1] == 0.5 && d.initial_velocity_sigma_mps == 0.2);
  const Scenario def;  // defaults: none
  assert_true(def.dispersion.thrust_scale == 1.0 && def.dispersion.exhaust_vel_scale == 1.0);
  assert_true(def.dispersion.mass_offset_kg == 0.0 && def.dispersion.thrust_dir_error_deg == 0.0);
  struct Case {
    const char* text;
    int line;
    const char* fragment;
  };
  const Case cases[] = {
      {"[dispersion]\nthrust_scale = 2\n", 2, "dispersion.thrust_scale"},
      {"[dispersion]\nexhaust_vel_scale = 0\n", 2, "dispersion.exhaust_vel_scale"},
      {"[dispersion]\nmass_offset_kg = -2400\n", 2, "dispersion.mass_offset_kg"},
      {"[dispersion]\nthrust_dir_error_deg = 20\n", 2, "dispersion.thrust_dir_error_deg"},
      {"[dispersion]\nthrust_dir_azimuth_deg = 400\n", 2, "dispersion.thrust_dir_azimuth_deg"},
      {"[dispersion]\ninitial_position_error_m = [1, 2]\n", 2, "expects 3 numbers"},
      {"[dispersion]\ninitial_position_error_m = 1\n", 2, "expects an array"},
      {"[dispersion]\ninitial_position_error_m = [1, x, 2]\n", 2, "bad number"},
      {"[dispersion]\ninitial_position_error_m = [1, 2, 3\n", 2, "unterminated array"},
      {"[dispersion]\ninitial_velocity_error_mps = [0, 0, 5000]\n", 2, "dispersion.initial_velocity_error_mps"},
      {"[dispersion]\ninitial_position_sigma_m = -1\n", 2, "dispersion.initial_position_sigma_m"},
      {"[vehicle]\nmass_kg = [1, 2, 3]\n", 2, "expects a single value"},
  };
  for (const Case& c : cases) {
    const std::string p = temp_file(c.text);
    const std::string msg = thrown_message([&] { sil::load_scenario(p); });
    unlink(p.c_str());
    const std::string where = p + ":" + std::to_string(c.line) + ": ";
    if (msg.rfind(where, 0) != 0 || !contains(msg, c.fragment)) {
      print_error("case %s: message '%s', want prefix '%s' and '%s'\n", c.text, msg.c_str(), where.c_str(), c.fragment);
      fail();
    }
  }
}


// ---------------------------------------------------------------- the rotating Moon

/// omega z x r, written out here (independent of sil::surface_velocity_mci).
Vec3 carried(double w, const Vec3& r) { return Vec3(-w * r.y(), w * r.x(), 0.0); }
/// Rz(a) v, written out.
Vec3 turn_z(double a, const Vec3& v) {
  return Vec3(std::cos(a) * v.x() - std::sin(a) * v.y(), std::sin(a) * v.x() + std::cos(a) * v.y(), v.z());
}

/// A vehicle at rest over the rotating ground 4 m above the site (v = omega z x r) falls onto the
/// point below it: the touchdown speeds are relative to the ground (0 horizontal; the inertial
/// speed is 3.32 m/s east), the contact lat/lon is the site's, and afterwards the vehicle rides
/// the surface: it stays over the same Moon-fixed point (lat/lon, MCMF position, height 0) while
/// its MCI position turns by omega t about z (closed form), with velocity omega z x r.
void test_rotating_ground_touchdown_and_ride(void** /*state*/) {
  const Scenario sc;  // default: the sidereal rate
  const double w = sc.moon.rotation_rate_radps;
  NEAR(w, 2.6617e-6, 0.0);
  const double rs = sc.moon.radius_m + sc.site.elevation_m;
  const Vec3 up = radial(sc.site.lat_deg, sc.site.lon_deg);
  const Vec3 r0 = (rs + 4.0) * up;
  Plant p = plant_above_site(4.0, carried(w, r0), up, sc);
  NEAR(p.ground_velocity_mci_mps().norm(), 0.0, 1e-12);
  NEAR(p.state().v_mci_mps.norm(), w * (rs + 4.0) * std::cos(sc.site.lat_deg * kDeg), 1e-12);  // 3.32 m/s
  const int n = steps_to_touchdown(p, coast(up), 0.02, 1000);
  assert_true(n > 0);
  double t_want = 0, v_want = 0;
  radial_fall(sc.moon.gm_m3ps2, rs, 4.0, &t_want, &v_want);
  const auto& td = p.touchdown();
  // Coriolis (2 w v ~ 2e-5 m/s^2) and centrifugal (w^2 R ~ 1e-5 m/s^2) over 2.2 s: < 1e-4 m/s.
  NEAR(td.horizontal_speed_mps, 0.0, 1e-4);
  NEAR(td.vertical_speed_mps, v_want, 1e-4);
  NEAR(td.t_s, t_want, 1e-4);
  NEAR(td.lat_deg, sc.site.lat_deg, 1e-8);  // 1e-8 deg = 0.3 mm
  NEAR(td.lon_deg, sc.site.lon_deg, 1e-8);
  NEAR((td.r_mcmf_m - rs * up).norm(), 0.0, 1e-3);
  // Inertially the contact point has turned with the Moon by omega t_contact.
  NEAR((td.r_mci_m - rs * radial(sc.site.lat_deg, sc.site.lon_deg + w * td.t_s / kDeg)).norm(), 0.0, 1e-3);
  // The monitor's touchdown speeds and gates: relative to the ground.
  sil::LandingMonitor mon(sc, sil::LandingMonitor::gated_phase_names());
  mon.finish(p);
  assert_true(mon.landed());
  for (const auto& g : mon.gates()) {
    if (g.name == "touchdown.horizontal_speed") NEAR(g.value, 0.0, 1e-4);
    if (g.name == "touchdown.vertical_speed") NEAR(g.value, v_want, 1e-4);
  }
  NEAR(mon.distance_to_target_m(), 0.0, 1e-3);
  // Riding the surface for 200 s.
  for (int i = 0; i < 10000; ++i) p.step(burn(7500.0, Vec3(1, 0, 0)), 0.02);
  const PlantState& x = p.state();
  const double t = x.t_s;
  NEAR(t, (n + 10000) * 0.02, 1e-9);
  NEAR((p.position_mcmf_m() - td.r_mcmf_m).norm(), 0.0, 1e-6);
  double lat = 0, lon = 0;
  sil::latlon_from_vector(p.position_mcmf_m(), &lat, &lon);
  NEAR(lat / kDeg, td.lat_deg, 1e-10);
  NEAR(lon / kDeg, td.lon_deg, 1e-10);
  NEAR(p.altitude_m(), 0.0, 1e-6);
  const Vec3 want = turn_z(w * t, td.r_mcmf_m);
  NEAR((x.r_mci_m - want).norm(), 0.0, 1e-6);
  NEAR((x.r_mci_m - td.r_mci_m).norm(), w * (t - td.t_s) * rs * std::cos(sc.site.lat_deg * kDeg), 1e-3);  // 1.3 m
  NEAR((x.v_mci_mps - carried(w, x.r_mci_m)).norm(), 0.0, 1e-12);
  NEAR(p.ground_velocity_mci_mps().norm(), 0.0, 1e-12);
}

/// The velocimeter of a vehicle at rest over the rotating ground (100 m up, beams about nadir)
/// reads 0 on every beam, truth and measurement (noise and scale errors off); the same vehicle at
/// inertial rest reads the ground's motion, -e . (omega z x r), on each beam.
void test_velocimeter_at_rest_over_ground(void** /*state*/) {
  Scenario sc;
  const double w = sc.moon.rotation_rate_radps;
  sc.velocimeter.sigma_mps = 0.0;
  sc.velocimeter.sigma_fraction = 0.0;
  sc.velocimeter.scale_sigma = 0.0;
  const Plant p(sc);
  const double t = 100.0;  // the Moon has turned: the MCI position of the site is Rz(w t) of its MCMF one
  const Vec3 up_mcmf = radial(sc.site.lat_deg, sc.site.lon_deg);
  const Vec3 r = turn_z(w * t, (sc.moon.radius_m + sc.site.elevation_m + 100.0) * up_mcmf);
  // +z_B up (beams down): the rotation from z to up about z x up.
  const Vec3 k = Vec3(0, 0, 1).cross(r.normalized());
  const double half = 0.5 * std::atan2(k.norm(), r.normalized().z());
  const Vec3 kq = std::sin(half) * k.normalized();
  const sil::Quat q(std::cos(half), kq.x(), kq.y(), kq.z());
  sil::Velocimeter vel(sc.velocimeter, w);
  const sil::VelocimeterSample m = vel.measure(t, r, carried(w, r), q, p.terrain());
  const auto beams = sil::velocimeter_beams(sc.velocimeter);
  for (size_t i = 0; i < beams.size(); ++i) {
    assert_true(m.valid[i]);
    NEAR(m.true_vel_mps[i], 0.0, 1e-12);
    NEAR(m.vel_mps[i], 0.0, 1e-12);
  }
  sil::Velocimeter vel2(sc.velocimeter, w);
  const sil::VelocimeterSample m2 = vel2.measure(t, r, Vec3::Zero(), q, p.terrain());
  for (size_t i = 0; i < beams.size(); ++i) NEAR(m2.true_vel_mps[i], -(q * beams[i]).dot(carried(w, r)), 1e-12);
}

/// Rotation 0: MCMF is MCI and the helpers return their input exactly (the bit-identity of the
/// non-rotating Moon rests on it).
void test_rotation_zero_is_identity(void** /*state*/) {
  const Vec3 r(1.2e6, -3.4e5, 1.1e6), v(-0.0, 12.5, -1.0);
  assert_true(sil::mcmf_of(0.0, 500.0, r) == r && sil::mci_of(0.0, 500.0, r) == r);
  assert_true(sil::mcmf_of(2.6617e-6, 0.0, r) == r);
  assert_true(sil::velocity_relative_to_surface_mci(0.0, r, v) == v);
  const Vec3 back = sil::mci_of(2.6617e-6, 600.0, sil::mcmf_of(2.6617e-6, 600.0, r));
  NEAR((back - r).norm(), 0.0, 1e-8);
  NEAR(sil::mcmf_of(2.6617e-6, 600.0, r).norm(), r.norm(), 1e-8);
}

}  // namespace

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_latlon),
      cmocka_unit_test(test_initial_state),
      cmocka_unit_test(test_kepler_dt_half_second),
      cmocka_unit_test(test_kepler_dt_lockstep),
      cmocka_unit_test(test_engine_full_thrust_10s),
      cmocka_unit_test(test_engine_limits),
      cmocka_unit_test(test_engine_mass_guard),
      cmocka_unit_test(test_slew_90deg),
      cmocka_unit_test(test_slew_antiparallel),
      cmocka_unit_test(test_slew_invalid_command),
      cmocka_unit_test(test_touchdown_free_fall),
      cmocka_unit_test(test_touchdown_tilt_and_drift),
      cmocka_unit_test(test_touchdown_powered_partial_step),
      cmocka_unit_test(test_touchdown_starting_on_ground),
      cmocka_unit_test(test_rotating_ground_touchdown_and_ride),
      cmocka_unit_test(test_velocimeter_at_rest_over_ground),
      cmocka_unit_test(test_rotation_zero_is_identity),
      cmocka_unit_test(test_sensor_known_answer),
      cmocka_unit_test(test_sensor_reproducible),
      cmocka_unit_test(test_sensor_statistics),
      cmocka_unit_test(test_sensor_bias_and_truth),
      cmocka_unit_test(test_default_toml),
      cmocka_unit_test(test_west_light_toml),
      cmocka_unit_test(test_scenario_syntax),
      cmocka_unit_test(test_scenario_errors),
      cmocka_unit_test(test_validate_scenario),
      cmocka_unit_test(test_dispersion_thrust_and_ve),
      cmocka_unit_test(test_dispersion_misalignment),
      cmocka_unit_test(test_dispersion_initial_state),
      cmocka_unit_test(test_dispersion_scenario),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
