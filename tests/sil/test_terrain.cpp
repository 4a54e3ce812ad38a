// cmocka tests of the terrain, the camera/lidar model and the touchdown judgement: determinism,
// one world at every scale, crater morphology and size-frequency slope, DEM loading (a generated
// contest TIFF, the real DEMs of ../shared when present), placement, bad DEMs, camera centring
// and noise, the footprint judgement on constructed slopes and boulders, and timings.
// References are computed here from the definitions (docs/terrain.md), not from the code.
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "sil/camera.hpp"
#include "sil/monitor.hpp"
#include "sil/plant.hpp"
#include "sil/rng.hpp"
#include "sil/scenario.hpp"
#include "sil/terrain.hpp"

// cmocka last (its fail() macro clashes with std::basic_ios::fail()); no extern "C" of its own.
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
extern "C" {
#include <cmocka.h>
}

using sil::Crater;
using sil::CraterField;
using sil::GridSpec;
using sil::Scenario;
using sil::Vec3;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

void check_near(double got, double want, double tol, const char* what, const char* file, int line) {
  if (std::fabs(got - want) <= tol) return;
  print_error("%s: got %.17g, want %.17g +- %.3g (off by %.3g)\n", what, got, want, tol, got - want);
  _fail(file, line);
}
#define NEAR(got, want, tol) check_near((got), (want), (tol), #got, __FILE__, __LINE__)

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string temp_path(const std::string& suffix) {
  char name[] = "/tmp/test_terrain_XXXXXX";
  const int fd = mkstemp(name);
  assert_true(fd >= 0);
  close(fd);
  unlink(name);
  return std::string(name) + suffix;
}

std::string write_text(const std::string& text) {
  const std::string p = temp_path(".toml");
  FILE* f = std::fopen(p.c_str(), "w");
  assert_non_null(f);
  std::fputs(text.c_str(), f);
  std::fclose(f);
  return p;
}

std::string thrown_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  fail_msg("expected an exception");
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

/// A crater field with only what a test asks for.
sil::TerrainConfig bare_config() {
  sil::TerrainConfig t;
  t.model = "craters";
  t.crater_density_per_m2 = 0.0;
  t.boulder_density_per_m2 = 0.0;
  t.regional_slope_deg = 0.0;
  return t;
}

/// A plane tilted by `slope_deg` (rising toward the azimuth `az_deg` from east).
class PlaneField : public sil::HeightField {
 public:
  PlaneField(double slope_deg, double az_deg)
      : gx_(std::tan(slope_deg * kDeg) * std::cos(az_deg * kDeg)), gy_(std::tan(slope_deg * kDeg) * std::sin(az_deg * kDeg)) {}
  double height_m(double e, double n) const override { return 3.0 + gx_ * e + gy_ * n; }

 private:
  double gx_, gy_;
};

// ---------------------------------------------------------------- determinism, one world

void test_determinism(void** /*state*/) {
  sil::TerrainConfig t;
  t.model = "craters";
  const CraterField a(t), b(t);
  t.seed = 2;
  const CraterField c(t);
  sil::Rng rng(99);
  int differ = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const double e = rng.uniform(-3000, 3000), no = rng.uniform(-3000, 3000);
    assert_true(a.height_m(e, no) == b.height_m(e, no));  // bit for bit
    if (std::fabs(a.height_m(e, no) - c.height_m(e, no)) > 1e-3) ++differ;
  }
  std::printf("   seed 1 vs 2: %d of %d heights differ by > 1 mm\n", differ, n);
  assert_true(differ > n * 9 / 10);
  const GridSpec g = GridSpec::centred(100, -50, 300, 0.5);
  assert_true(cv::norm(a.render(g), b.render(g), cv::NORM_INF) == 0.0);
  // Far from the site (perilune is ~390 km away in the plane) the function is defined and finite.
  assert_true(std::isfinite(a.height_m(390000.0, -2.0e5)));
}

void test_render_equals_point_queries(void** /*state*/) {
  sil::TerrainConfig t;
  t.model = "craters";
  t.boulder_density_per_m2 = 0.5;  // plenty of boulders in view
  const CraterField f(t);
  // At 0.1 m every class (D >= 0.5 m) and every boulder (>= 0.2 m) is rendered.
  const GridSpec g = GridSpec::centred(-321.0, 77.0, 400, 0.1);
  const cv::Mat m = f.render(g);
  double worst = 0.0;
  for (int i = 0; i < g.rows; i += 3) {
    for (int j = 0; j < g.cols; j += 3) {
      worst = std::fmax(worst, std::fabs(m.at<float>(i, j) - f.height_m(g.east_of(j), g.north_of(i))));
    }
  }
  std::printf("   0.1 m render vs point queries: max difference %.2e m\n", worst);
  assert_true(worst < 1e-3);  // float32 storage of heights within ~100 m
}

/// The 0.1 m map box-averaged to 1 m equals the 1 m map of the same area within the noise.
void test_scale_consistency(void** /*state*/) {
  Scenario sc;
  sc.terrain.model = "craters";
  const sil::Terrain terrain(sc);
  sil::Camera cam(sc);
  const sil::SiteFrame& fr = terrain.frame();
  // Coarse: 2400 m above the site (pixel centres on whole metres); fine: hovering 100 m above
  // (37.55, -12.55), so that its 10 x 10 blocks (centred 49.55 m from it) are on whole metres.
  const double fe = 37.55, fn = -12.55;
  const sil::ElevationMap coarse =
      cam.capture(sil::MapKind::Coarse, fr.mci_from_local(0, 0, terrain.field().height_m(0, 0) + 2400.0), terrain);
  const sil::ElevationMap fine =
      cam.capture(sil::MapKind::Fine, fr.mci_from_local(fe, fn, terrain.field().height_m(fe, fn) + 100.0), terrain);
  cv::Mat avg;
  cv::resize(fine.height_m, avg, cv::Size(100, 100), 0, 0, cv::INTER_AREA);  // 10 x 10 means
  // Block (0, 0) is centred at fine pixel (4.5, 4.5).
  const double e00 = fine.grid.east_of(4.5), n00 = fine.grid.north_of(4.5);
  const int j0 = static_cast<int>(std::lround(e00 - coarse.grid.east0_m));
  const int i0 = static_cast<int>(std::lround(coarse.grid.north0_m - n00));
  NEAR(coarse.grid.east_of(j0), e00, 1e-6);
  NEAR(coarse.grid.north_of(i0), n00, 1e-6);
  double sum = 0, sum2 = 0, worst = 0;
  for (int i = 0; i < 100; ++i) {
    for (int j = 0; j < 100; ++j) {
      const double d = avg.at<float>(i, j) - coarse.height_m.at<float>(i0 + i, j0 + j);
      sum += d;
      sum2 += d * d;
      worst = std::fmax(worst, std::fabs(d));
    }
  }
  const double mean = sum / 1e4, rms = std::sqrt(sum2 / 1e4);
  const double noise = std::hypot(sc.camera.coarse_noise_m, sc.camera.fine_noise_m / 10.0);
  std::printf("   0.1 m map averaged to 1 m minus the 1 m map: mean %.4f m, rms %.4f m (noise %.3f m), max %.3f m\n", mean,
              rms, noise, worst);
  assert_true(std::fabs(mean) < 0.02);
  assert_true(rms < 1.25 * noise);
  // Without noise what is left is point sample vs pixel mean and the sub-pixel craters.
  const cv::Mat c0 = terrain.field().render(coarse.grid), f0 = terrain.field().render(fine.grid);
  cv::resize(f0, avg, cv::Size(100, 100), 0, 0, cv::INTER_AREA);
  sum2 = 0;
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j) {
      const double d = avg.at<float>(i, j) - c0.at<float>(i0 + i, j0 + j);
      sum2 += d * d;
    }
  std::printf("   noise-free: rms %.4f m\n", std::sqrt(sum2 / 1e4));
  assert_true(std::sqrt(sum2 / 1e4) < 0.05);
}

// ---------------------------------------------------------------- crater morphology and population

/// An isolated generated fresh crater: depth (rim crest to floor) / D = depth_ratio, rim above the
/// surroundings = rim_ratio D, paraboloid bowl, ejecta decreasing outward to zero at 2.5 R.
void test_isolated_crater(void** /*state*/) {
  sil::TerrainConfig t = bare_config();
  t.crater_density_per_m2 = 2e-3;  // only 60-120 m craters, sparse: ~0.3 per km^2
  t.crater_d_min_m = 60.0;
  t.crater_d_max_m = 120.0;
  t.min_freshness = 1.0;  // all fresh
  const CraterField f(t);
  const std::vector<Crater> all = f.craters_in(-20000, 20000, -20000, 20000);
  const Crater* iso = nullptr;
  for (const Crater& c : all) {
    bool alone = true;
    for (const Crater& o : all) {
      if (&o != &c && std::hypot(o.east_m - c.east_m, o.north_m - c.north_m) < 2.5 * 0.5 * (c.diameter_m + o.diameter_m) + 10) {
        alone = false;
        break;
      }
    }
    if (alone) {
      iso = &c;
      break;
    }
  }
  assert_non_null(iso);
  const double D = iso->diameter_m, R = 0.5 * D, off = f.mean_offset_m();
  auto h = [&](double r, double az) {
    return f.height_m(iso->east_m + r * std::cos(az), iso->north_m + r * std::sin(az)) + off;
  };
  const double floor_m = h(0, 0);
  double rim = -1e9;
  for (int k = 0; k < 360; ++k) rim = std::fmax(rim, h(R, k * kDeg));
  const double far = h(3.0 * R, 0.3);
  std::printf("   crater D %.2f m: depth/D %.4f (want 0.2), rim/D %.4f (want 0.04), far field %.2e m; %zu craters in "
              "the 40 km square\n",
              D, (rim - floor_m) / D, (rim - far) / D, far, all.size());
  NEAR((rim - floor_m) / D, 0.2, 1e-9);
  NEAR((rim - far) / D, 0.04, 1e-9);
  NEAR(far, 0.0, 1e-12);
  // Bowl: h(R/2) = rim - 0.75 depth; ejecta: (x^-3 - 2.5^-3) / (1 - 2.5^-3) of the rim at 1.5 R.
  NEAR(h(0.5 * R, 1.0), 0.04 * D - 0.75 * 0.2 * D, 1e-9);
  const double e3 = std::pow(2.5, -3.0);
  NEAR(h(1.5 * R, 2.0), 0.04 * D * (std::pow(1.5, -3.0) - e3) / (1 - e3), 1e-9);
  double prev = h(R, 0.5);
  for (int k = 1; k <= 30; ++k) {  // outward from the rim crest: strictly falling to zero
    const double x = 1.0 + 1.5 * k / 30.0, hk = h(x * R, 0.5);
    assert_true(hk < prev || (k == 30 && hk == 0.0));
    prev = hk;
  }
  NEAR(h(2.5 * R + 1e-6, 0.5), 0.0, 1e-12);
}

/// Cumulative N(>D) of the generated field follows D^-b: the log-log slope over 1-32 m.
void fit_sfd(double b, double want) {
  sil::TerrainConfig t;
  t.model = "craters";
  t.sfd_slope = b;
  const CraterField f(t);
  const double half = 700.0;
  const std::vector<Crater> cs = f.craters_in(-half, half, -half, half);
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (double d = 1.0; d <= 32.0 + 1e-9; d *= std::sqrt(2.0)) {
    long count = 0;
    for (const Crater& c : cs) count += c.diameter_m > d;
    const double x = std::log(d), y = std::log(static_cast<double>(count));
    sx += x, sy += y, sxx += x * x, sxy += x * y, ++n;
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  long ge1 = 0;
  for (const Crater& c : cs) ge1 += c.diameter_m > 1.0;
  const double k_est = ge1 / (4 * half * half);
  std::printf("   sfd_slope %.1f: %zu craters in 1.4 km square, fitted cumulative slope %.3f (want %.1f), "
              "N(>1 m) %.4f per m^2 (want %.4f)\n",
              b, cs.size(), slope, -want, k_est, t.crater_density_per_m2 * (1 - std::pow(1000.0, -b)));
  NEAR(slope, -want, 0.08);
  NEAR(k_est / t.crater_density_per_m2, 1.0, 0.03);
}
void test_size_frequency_slope(void** /*state*/) {
  fit_sfd(2.0, 2.0);
  fit_sfd(3.0, 3.0);
}

/// Boulders: only around fresh craters >= 16 m, within the ejecta extent, sizes in [0.2, 2] m.
void test_boulders(void** /*state*/) {
  sil::TerrainConfig t;
  t.model = "craters";
  const CraterField f(t);
  const double half = 1000.0;
  std::vector<Crater> cs, carriers;  // craters >= 16 m; those with boulders
  for (const Crater& c : f.craters_in(-half - 1300, half + 1300, -half - 1300, half + 1300)) {
    if (c.diameter_m >= 16.0) cs.push_back(c);
    if (c.boulders) carriers.push_back(c);
  }
  const std::vector<sil::Boulder> bs = f.boulders_in(-half, half, -half, half);
  assert_true(bs.size() > 100);
  long tall = 0;
  for (const sil::Boulder& b : bs) {
    assert_true(b.diameter_m >= 0.2 && b.diameter_m <= 2.0);
    assert_true(b.height_m >= 0.3 * b.diameter_m - 1e-12 && b.height_m <= 0.5 * b.diameter_m + 1e-12);
    tall += b.height_m > 0.2;
    bool near = false;
    for (const Crater& c : carriers) {
      if (std::hypot(b.east_m - c.east_m, b.north_m - c.north_m) < 2.5 * 0.5 * c.diameter_m + 3.0) {
        near = true;
        break;
      }
    }
    assert_true(near);
  }
  for (const Crater& c : carriers) assert_true(c.diameter_m >= 16.0 && c.depth_m / c.diameter_m >= 0.2 * (0.25 + 0.75 * 0.8) - 1e-12);
  const long with = static_cast<long>(carriers.size()), big = static_cast<long>(cs.size());
  std::printf("   %zu boulders in a 2 km square (%ld taller than 0.2 m); %ld of %ld craters >= 16 m carry boulders\n",
              bs.size(), tall, with, big);
  assert_true(with > 0.1 * big && with < 0.3 * big);
  // A boulder is in the height field: its top stands out of the ground around it.
  const sil::Boulder& b = bs.front();
  const double top = f.height_m(b.east_m, b.north_m);
  const double side = f.height_m(b.east_m + 0.5 * b.diameter_m + 0.01, b.north_m);
  assert_true(top - side > 0.5 * b.height_m);
}

/// Mean level: the site-centred 2400 m square averages to the site elevation.
void test_mean_level(void** /*state*/) {
  for (unsigned long long seed = 1; seed <= 3; ++seed) {
    sil::TerrainConfig t;
    t.model = "craters";
    t.seed = seed;
    const CraterField f(t);
    const double m = cv::mean(f.render(GridSpec::centred(0, 0, 480, 5.0)))[0];
    std::printf("   seed %llu: offset %.3f m, mean of the 2400 m square at 5 m %.4f m\n", seed, f.mean_offset_m(), m);
    assert_true(std::fabs(m) < 0.1);
  }
}

/// Safe area: the fraction of random 5 m footprints that pass, and the distance to a safe site.
void test_safe_fraction(void** /*state*/) {
  Scenario sc;
  sc.terrain.model = "craters";
  const sil::Terrain terrain(sc);
  sil::SafetyConfig crit = sc.safety;
  crit.sample_m = 0.1;
  sil::Rng rng(3);
  int safe = 0;
  const int n = 300;
  for (int i = 0; i < n; ++i) {
    safe += sil::judge_footprint(terrain.field(), rng.uniform(-1000, 1000), rng.uniform(-1000, 1000), crit).safe;
  }
  const double frac = static_cast<double>(safe) / n;
  // From 5 random points: the nearest safe footprint on a 5 m spiral of rings.
  sil::SafetyConfig screen = sc.safety;
  screen.sample_m = 0.25;
  double worst = 0.0;
  for (int k = 0; k < 5; ++k) {
    const double e0 = rng.uniform(-1000, 1000), n0 = rng.uniform(-1000, 1000);
    double found = -1.0;
    for (int ring = 0; ring <= 60 && found < 0; ++ring) {
      const int steps = ring == 0 ? 1 : 8 * ring;
      for (int s = 0; s < steps && found < 0; ++s) {
        const double a = 2 * kPi * s / steps, r = 5.0 * ring;
        const double e = e0 + r * std::cos(a), no = n0 + r * std::sin(a);
        // Screen at 0.25 m, confirm at the full 0.05 m sampling.
        if (sil::judge_footprint(terrain.field(), e, no, screen).safe &&
            sil::judge_footprint(terrain.field(), e, no, sc.safety).safe) {
          found = r;
        }
      }
    }
    worst = std::fmax(worst, found < 0 ? 1e9 : found);
  }
  std::printf("   craters seed 1: %.1f %% of %d random 5 m footprints are safe; farthest nearest-safe site of 5 "
              "random points: %.0f m\n",
              100 * frac, n, worst);
  assert_true(frac > 0.3 && frac < 0.85);
  assert_true(worst <= 300.0);
}

// ---------------------------------------------------------------- DEMs

/// Writes a TIFF of `m` to a fresh temp path.
std::string write_tiff(const cv::Mat& m) {
  const std::string p = temp_path(".tif");
  assert_true(cv::imwrite(p, m));
  return p;
}

std::string dem_scenario(const std::string& tif, double res, double unit, const std::string& extra = "") {
  return "[site]\nelevation_m = -2641.0\n[terrain]\nmodel = \"dem\"\ndem_path = \"" + tif + "\"\ndem_res_m = " +
         std::to_string(res) + "\ndem_unit_m = " + std::to_string(unit) + "\n" + extra;
}

/// A contest-format 8-bit TIFF: placement, grey level x unit, median at the site elevation,
/// bilinear between pixels, the tapered edge outside.
void test_dem_contest_tiff(void** /*state*/) {
  const int rows = 201, cols = 301;
  cv::Mat g(rows, cols, CV_8UC1);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) g.at<uint8_t>(i, j) = static_cast<uint8_t>((i + 2 * j) % 256);
  const std::string tif = write_tiff(g);
  const std::string toml = write_text(dem_scenario(tif, 0.1, 0.1));
  const Scenario sc = sil::load_scenario(toml);
  unlink(toml.c_str());
  unlink(tif.c_str());
  assert_non_null(sc.terrain.dem.get());
  const sil::DemGrid& d = *sc.terrain.dem;
  assert_int_equal(d.rows, rows);
  assert_int_equal(d.cols, cols);
  std::vector<double> v;
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) v.push_back(0.1 * g.at<uint8_t>(i, j));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  const double median = v[v.size() / 2];
  NEAR(d.median_m, median, 1e-12);
  const sil::Terrain terrain(sc);
  // Centre pixel (100, 150) at the site; column +1 = 0.1 m east, row +1 = 0.1 m south.
  const double want_c = 0.1 * g.at<uint8_t>(100, 150) - median;
  NEAR(terrain.field().height_m(0, 0), want_c, 1e-9);
  const Vec3 site = terrain.frame().mci_from_local(0, 0, 0);
  NEAR(terrain.height_m(site), -2641.0 + want_c, 1e-6);
  for (int k = 0; k < 20; ++k) {
    const int i = (37 * k) % rows, j = (53 * k + 11) % cols;
    const double e = (j - 150) * 0.1, n = -(i - 100) * 0.1;
    NEAR(terrain.field().height_m(e, n), 0.1 * g.at<uint8_t>(i, j) - median, 1e-9);
    assert_true(terrain.field().known(e, n));
  }
  // Bilinear: halfway between (10, 20) and (10, 21) (values 50 and 52 -> 5.1 m).
  NEAR(terrain.field().height_m((20.5 - 150) * 0.1, -(10 - 100) * 0.1), 5.1 - median, 1e-9);
  // Outside: edge value just past the east edge, blended to 0 (the median) 500 m out.
  const double e_edge = (300 - 150) * 0.1, n_row = -(50 - 100) * 0.1;
  const double edge = 0.1 * g.at<uint8_t>(50, 300) - median;
  NEAR(terrain.field().height_m(e_edge + 1e-3, n_row), edge, 1e-6);
  NEAR(terrain.field().height_m(e_edge + 250.0, n_row), 0.5 * edge, 1e-9);  // smoothstep(0.5) = 0.5
  NEAR(terrain.field().height_m(e_edge + 600.0, n_row), 0.0, 0.0);
  assert_false(terrain.field().known(e_edge + 0.05, n_row));
  // The camera sees the DEM where it is: a 0.1 m map centred on the site reproduces the pixels.
  sil::Scenario cs = sc;
  cs.camera.fine_noise_m = 0.0;
  sil::Camera cam(cs);
  const sil::ElevationMap m = cam.capture(sil::MapKind::Fine, terrain.frame().mci_from_local(0, 0, 100.0), terrain);
  assert_true(std::isnan(m.height_m.at<float>(0, 0)));  // 50 m west of the site: outside the DEM
  for (int k = 0; k < 20; ++k) {
    const int i = (37 * k) % rows, j = (53 * k + 11) % cols;
    NEAR(m.height_m.at<float>(500 + i - 100, 500 + j - 150), 0.1 * g.at<uint8_t>(i, j) - median, 1e-5);
  }
}

/// A generated map written as a contest TIFF and read back: the same terrain to half a level.
void test_contest_tiff_round_trip(void** /*state*/) {
  sil::TerrainConfig t;
  t.model = "craters";
  const CraterField f(t);
  const cv::Mat h = f.render(GridSpec::centred(0, 0, 300, 0.1));
  const std::string tif = temp_path(".tif");
  const double lo = sil::save_contest_tiff(h, tif, 0.1);
  const std::shared_ptr<const sil::DemGrid> d = sil::load_dem(tif, 0.1, 0.1, std::nan(""));
  unlink(tif.c_str());
  const sil::DemField df(d, 0.0);
  double worst = 0;
  for (int i = 0; i < 300; i += 7)
    for (int j = 0; j < 300; j += 7) {
      const double back = df.height_m(df.east_of_col(j), df.north_of_row(i)) + d->median_m + lo;
      worst = std::fmax(worst, std::fabs(back - h.at<float>(i, j)));
    }
  std::printf("   contest TIFF round trip: max error %.4f m (half a level: 0.05 m)\n", worst);
  assert_true(worst <= 0.05 + 1e-5);
  cv::Mat steep(2, 2, CV_32FC1, cv::Scalar(0.0f));
  steep.at<float>(0, 0) = 30.0f;
  assert_true(contains(thrown_message([&] { sil::save_contest_tiff(steep, tif, 0.1); }), "255 levels"));
}

std::string real_dem(const std::string& name) { return "../shared/data/real-dem/" + name; }

bool have_shared() {
  struct stat st {};
  return stat("../shared/data/real-dem", &st) == 0;
}

/// The three real DEMs of ../shared (SOURCES.md: sizes, units, ranges).
void test_real_dems(void** /*state*/) {
  if (!have_shared()) {
    std::printf("   SKIP: ../shared/data/real-dem not found (run from the repository root beside shared/)\n");
    skip();
  }
  struct Case {
    const char* file;
    int rows, cols;
    double res, unit, nodata, lo, hi;
  };
  const Case cases[] = {
      {"moon_spole_85S_nacstereo_1p08m.tif", 405, 450, 1.078, 1.0, -1e6, -1112.6, -1065.9},
      {"moon_kepler_crater_lola_47p7m.tif", 804, 804, 47.68, 0.5, -32768, -3072.5, 139.0},
      {"mars_hirise_DTEEC_010228_1490_crop_1p01m.tif", 120, 70, 1.01, 1.0, std::nan(""), 753.3, 792.3},
  };
  for (const Case& c : cases) {
    char extra[64] = "";
    if (!std::isnan(c.nodata)) std::snprintf(extra, sizeof extra, "dem_nodata = %.1f\n", c.nodata);
    char cwd[4096];
    assert_non_null(getcwd(cwd, sizeof cwd));
    const std::string abs = std::string(cwd) + "/" + real_dem(c.file);  // the scenario file is in /tmp
    const std::string toml2 = write_text(dem_scenario(abs, c.res, c.unit, extra));
    const Scenario sc = sil::load_scenario(toml2);
    unlink(toml2.c_str());
    const sil::DemGrid& d = *sc.terrain.dem;
    assert_int_equal(d.rows, c.rows);
    assert_int_equal(d.cols, c.cols);
    NEAR(d.min_m, c.lo, 0.06);
    NEAR(d.max_m, c.hi, 0.06);
    assert_int_equal(d.nodata_count, 0);
    // Placement: the centre pixel at the site elevation + (its value - median).
    cv::Mat raw = cv::imread(abs, cv::IMREAD_UNCHANGED);
    cv::Mat r64;
    raw.convertTo(r64, CV_64F);
    const double centre = r64.at<double>(c.rows / 2, c.cols / 2) * c.unit;
    const sil::Terrain terrain(sc);
    NEAR(terrain.height_m(terrain.frame().mci_from_local(0, 0, 0)), -2641.0 + centre - d.median_m, 1e-6);
    const double e = 7 * c.res, n = -3 * c.res;  // pixel (rows/2 + 3, cols/2 + 7)
    NEAR(terrain.field().height_m(e, n), r64.at<double>(c.rows / 2 + 3, c.cols / 2 + 7) * c.unit - d.median_m, 1e-6);
    const sil::FootprintJudgement j = terrain.judge(terrain.frame().mci_from_local(0, 0, 0), sc.safety);
    std::printf("   %s: %d x %d, %.1f .. %.1f m, median %.1f m; site footprint slope %.2f deg, roughness %.3f m, %s\n",
                c.file, d.cols, d.rows, d.min_m, d.max_m, d.median_m, j.slope_deg, j.roughness_m, j.reason.c_str());
    assert_true(std::isfinite(j.slope_deg) && std::isfinite(j.roughness_m));
  }
}

/// Bad DEMs: every case a clear error at the scenario line of dem_path.
void test_bad_dems(void** /*state*/) {
  const std::string garbage = temp_path(".tif");
  {
    FILE* f = std::fopen(garbage.c_str(), "w");
    assert_non_null(f);
    std::fputs("this is not a TIFF\n", f);
    std::fclose(f);
  }
  const std::string colour = write_tiff(cv::Mat(10, 10, CV_8UC3, cv::Scalar(1, 2, 3)));
  cv::Mat nanmap(10, 10, CV_32FC1, cv::Scalar(1.0f));
  nanmap.at<float>(3, 4) = std::nanf("");
  const std::string with_nan = write_tiff(nanmap);
  const std::string all_nodata = write_tiff(cv::Mat(10, 10, CV_16SC1, cv::Scalar(-32768)));
  const std::string tiny = write_tiff(cv::Mat(1, 1, CV_8UC1, cv::Scalar(5)));
  const std::string empty = temp_path(".tif");
  FILE* f = std::fopen(empty.c_str(), "w");
  assert_non_null(f);
  std::fclose(f);
  struct Case {
    std::string path, extra, fragment;
  };
  const Case cases[] = {
      {"/tmp/test_terrain_no_such.tif", "", "cannot open DEM file"},
      {"/tmp", "", "not a regular file"},
      {empty, "", "is empty"},
      {garbage, "", "cannot decode"},
      {colour, "", "3 channels"},
      {with_nan, "", "NaN or infinite pixels (first at row 3, column 4)"},
      {all_nodata, "dem_nodata = -32768\n", "every pixel is no-data"},
      {tiny, "", "at least 2 x 2"},
  };
  for (const Case& c : cases) {
    const std::string toml = write_text("[terrain]\nmodel = \"dem\"\n\ndem_path = \"" + c.path + "\"\n" + c.extra);
    const std::string msg = thrown_message([&] { sil::load_scenario(toml); });
    unlink(toml.c_str());
    if (msg.rfind(toml + ":4: ", 0) != 0 || !contains(msg, c.fragment)) {
      print_error("DEM %s: message '%s', want prefix '%s:4: ' and '%s'\n", c.path.c_str(), msg.c_str(), toml.c_str(),
                  c.fragment.c_str());
      fail();
    }
  }
  for (const std::string& p : {garbage, colour, with_nan, all_nodata, tiny, empty}) unlink(p.c_str());
  // Parameters: a DEM model without a path, bad units; in code, the Terrain reports the key.
  const std::string t1 = write_text("[terrain]\nmodel = \"dem\"\n");
  assert_true(contains(thrown_message([&] { sil::load_scenario(t1); }), ":2: terrain.dem_path is required"));
  unlink(t1.c_str());
  const std::string t2 = write_text("[terrain]\nmodel = \"dem\"\ndem_path = \"x.tif\"\ndem_unit_m = 0\n");
  assert_true(contains(thrown_message([&] { sil::load_scenario(t2); }), ":4: terrain.dem_unit_m"));
  unlink(t2.c_str());
  Scenario sc;
  sc.terrain.model = "dem";
  sc.terrain.dem_path = "/tmp/test_terrain_no_such.tif";
  assert_true(contains(thrown_message([&] { sil::Terrain t(sc); }), "terrain.dem_path: cannot open DEM file"));
}

/// No-data pixels: filled for the height, not "known"; a footprint over them is unsafe.
void test_dem_nodata(void** /*state*/) {
  cv::Mat m(50, 50, CV_16SC1, cv::Scalar(100));
  for (int i = 20; i < 25; ++i)
    for (int j = 20; j < 25; ++j) m.at<int16_t>(i, j) = -32768;
  const std::string tif = write_tiff(m);
  const std::shared_ptr<const sil::DemGrid> d = sil::load_dem(tif, 1.0, 0.5, -32768);
  unlink(tif.c_str());
  assert_int_equal(d->nodata_count, 25);
  NEAR(d->median_m, 50.0, 0.0);
  const sil::DemField f(d, 100.0);
  NEAR(f.height_m(f.east_of_col(22), f.north_of_row(22)), 0.0, 1e-12);  // filled from the flat surroundings
  assert_false(f.known(f.east_of_col(22), f.north_of_row(22)));
  assert_true(f.known(f.east_of_col(10), f.north_of_row(10)));
  const sil::SafetyConfig c;
  // Centred on the hole: nothing known; beside it (column 18, the hole from column 20): partly.
  const sil::FootprintJudgement j0 = sil::judge_footprint(f, f.east_of_col(22), f.north_of_row(22), c);
  assert_false(j0.known || j0.safe);
  assert_true(contains(j0.reason, "footprint not known (7837 of 7837"));
  const sil::FootprintJudgement j = sil::judge_footprint(f, f.east_of_col(18), f.north_of_row(22), c);
  assert_false(j.known);
  assert_false(j.safe);
  if (!contains(j.reason, "not fully known")) fail_msg("reason: %s", j.reason.c_str());
  assert_true(sil::judge_footprint(f, f.east_of_col(10), f.north_of_row(10), c).safe);
}

// ---------------------------------------------------------------- camera

void test_camera_centred(void** /*state*/) {
  Scenario sc;
  sc.terrain.model = "craters";
  sc.camera.coarse_noise_m = sc.camera.fine_noise_m = 0.0;
  const sil::Terrain terrain(sc);
  sil::Camera cam(sc);
  const double e = 123.4, n = -56.7;
  const double h0 = terrain.field().height_m(e, n);
  const Vec3 r = terrain.frame().mci_from_local(e, n, h0 + 100.0);
  const sil::ElevationMap m = cam.capture(sil::MapKind::Fine, r, terrain);
  assert_int_equal(m.height_m.rows, 1000);
  assert_int_equal(m.height_m.cols, 1000);
  assert_int_equal(m.height_m.type(), CV_32FC1);
  assert_int_equal(m.centre_row, 500);
  assert_int_equal(m.centre_col, 500);
  NEAR(m.centre_east_m, e, 1e-6);
  NEAR(m.centre_north_m, n, 1e-6);
  NEAR(m.lander_altitude_m, 100.0, 1e-6);
  NEAR(m.datum_m, -2641.0, 0.0);
  NEAR((m.centre_mci_m - terrain.frame().mci_from_local(e, n, 0.0)).norm(), 0.0, 1e-6);
  // The centre pixel is the ground straight below; +10 columns = 1 m east, -10 rows = 1 m north.
  NEAR(m.height_m.at<float>(500, 500), h0, 1e-3);
  NEAR(m.height_m.at<float>(500, 510), terrain.field().height_m(e + 1.0, n), 1e-3);
  NEAR(m.height_m.at<float>(490, 500), terrain.field().height_m(e, n + 1.0), 1e-3);
  NEAR(m.east_offset_m(510), 1.0, 1e-12);
  NEAR(m.north_offset_m(490), 1.0, 1e-12);
  // Pixel -> MCI -> plane gives the pixel's own plane coordinates back.
  double pe = 0, pn = 0;
  assert_true(terrain.frame().local_from_mci(m.pixel_mci(terrain.frame(), 490, 510, 3.0), &pe, &pn));
  NEAR(pe, e + 1.0, 1e-6);
  NEAR(pn, n + 1.0, 1e-6);
  // Coarse: 2300 x 2300 at 1 m, centre pixel 1150 below the lander at 2.4 km.
  const sil::ElevationMap c = cam.capture(sil::MapKind::Coarse, terrain.frame().mci_from_local(e, n, h0 + 2400.0), terrain);
  assert_int_equal(c.height_m.rows, 2300);
  assert_int_equal(c.centre_row, 1150);
  NEAR(c.grid.east_of(1150), e, 1e-9);
  NEAR(c.grid.north_of(1150), n, 1e-9);
  NEAR(c.grid.east_of(0), e - 1150.0, 1e-9);
  NEAR(c.lander_altitude_m, 2400.0, 1e-6);
  assert_int_equal(c.capture_index, 1);
  // A lander with an odd map size: the middle pixel.
  assert_int_equal(cam.capture(r, terrain, 5, 1.0, 0.0).centre_row, 2);
}

void test_camera_noise_and_nodata(void** /*state*/) {
  Scenario sc;
  sc.terrain.model = "craters";
  const sil::Terrain terrain(sc);
  const Vec3 r = terrain.frame().mci_from_local(10.0, 20.0, 100.0);
  sc.camera.fine_noise_m = 0.05;
  sil::Camera a(sc), b(sc);
  const sil::ElevationMap ma = a.capture(sil::MapKind::Fine, r, terrain);
  const sil::ElevationMap mb = b.capture(sil::MapKind::Fine, r, terrain);
  assert_true(cv::norm(ma.height_m, mb.height_m, cv::NORM_INF) == 0.0);  // same seed, same map
  const sil::ElevationMap ma2 = a.capture(sil::MapKind::Fine, r, terrain);
  assert_true(cv::norm(ma.height_m, ma2.height_m, cv::NORM_INF) > 0.0);  // next capture: new noise
  const cv::Mat truth = terrain.field().render(ma.grid);
  cv::Scalar mean, sd;
  cv::meanStdDev(ma.height_m - truth, mean, sd);
  std::printf("   fine noise: mean %.5f m, sigma %.5f m (want 0.05)\n", mean[0], sd[0]);
  NEAR(mean[0], 0.0, 5e-4);
  NEAR(sd[0], 0.05, 1e-3);
  // No-data: isolated pixels and discs become NaN.
  sc.camera.fine_noise_m = 0.0;
  sc.camera.nodata_fraction = 0.05;
  sc.camera.nodata_patches = 3;
  sc.camera.nodata_patch_radius_px = 30;
  sil::Camera c(sc);
  const sil::ElevationMap mc = c.capture(sil::MapKind::Fine, r, terrain);
  cv::Mat nanmask(mc.height_m.size(), CV_8UC1);
  for (int i = 0; i < nanmask.rows; ++i)
    for (int j = 0; j < nanmask.cols; ++j) nanmask.at<uint8_t>(i, j) = std::isnan(mc.height_m.at<float>(i, j)) ? 255 : 0;
  const double frac = cv::countNonZero(nanmask) / 1e6;
  const double discs = 3 * kPi * 30 * 30 / 1e6;  // at most (discs may overlap or be cut at the edge)
  std::printf("   no-data fraction %.4f (isolated 0.05 + discs <= %.4f)\n", frac, discs);
  assert_true(frac > 0.047 && frac < 0.05 + discs + 0.004);
  const cv::Mat known = ~nanmask;
  assert_true(cv::norm(mc.height_m, truth, cv::NORM_INF, known) == 0.0);  // the rest untouched
  assert_true(contains(thrown_message([&] { c.capture(r, terrain, 0, 0.1, 0.0); }), "map size"));
  assert_true(contains(thrown_message([&] { c.capture(r, terrain, 10, -1.0, 0.0); }), "resolution"));
  assert_true(contains(thrown_message([&] { c.capture(-r, terrain, 10, 1.0, 0.0); }), "hemisphere"));
}

/// Timing of the two maps (the targets: well under 1 s each) and of a point query.
void test_timings(void** /*state*/) {
  Scenario sc;
  sc.terrain.model = "craters";
  const sil::Terrain terrain(sc);
  sil::Camera cam(sc);
  const Vec3 r24 = terrain.frame().mci_from_local(0, 0, 2400.0), r100 = terrain.frame().mci_from_local(300, -200, 100.0);
  auto t0 = std::chrono::steady_clock::now();
  const sil::ElevationMap c = cam.capture(sil::MapKind::Coarse, r24, terrain);
  const double tc = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  const sil::ElevationMap f = cam.capture(sil::MapKind::Fine, r100, terrain);
  const double tf = seconds_since(t0);
  sil::Rng rng(1);
  double sum = 0;
  const int n = 100000;
  t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) sum += terrain.height_m(terrain.frame().mci_from_local(rng.uniform(-1e3, 1e3), rng.uniform(-1e3, 1e3), 50));
  const double tq = seconds_since(t0) / n;
  t0 = std::chrono::steady_clock::now();
  const sil::FootprintJudgement j = terrain.judge(terrain.frame().mci_from_local(5, 5, 0), sc.safety);
  const double tj = seconds_since(t0);
  std::printf("   camera: 2300 x 2300 at 1 m in %.3f s, 1000 x 1000 at 0.1 m in %.3f s (with noise); "
              "Terrain::height_m %.2f us; footprint judgement (%d samples) %.1f ms\n",
              tc, tf, tq * 1e6, j.samples, tj * 1e3);
  assert_true(std::isfinite(sum) && c.height_m.rows == 2300 && f.height_m.rows == 1000);
  assert_true(tc < 2.0 && tf < 2.0);   // generous for a shared machine; measured ~0.2 s and ~0.03 s
  assert_true(tq < 50e-6);
}

// ---------------------------------------------------------------- touchdown judgement

void test_judgement_slope(void** /*state*/) {
  const sil::SafetyConfig c;  // 5 m, 8 deg, 0.2 m
  const sil::FootprintJudgement s10 = sil::judge_footprint(PlaneField(10.0, 30.0), 12.0, -7.0, c);
  const sil::FootprintJudgement s5 = sil::judge_footprint(PlaneField(5.0, 200.0), 12.0, -7.0, c);
  std::printf("   plane 10 deg: slope %.6f roughness %.2e -> %s; plane 5 deg: slope %.6f -> %s (%d samples)\n",
              s10.slope_deg, s10.roughness_m, s10.reason.c_str(), s5.slope_deg, s5.reason.c_str(), s5.samples);
  NEAR(s10.slope_deg, 10.0, 1e-9);
  NEAR(s10.roughness_m, 0.0, 1e-9);
  assert_false(s10.safe);
  assert_true(contains(s10.reason, "slope"));
  NEAR(s5.slope_deg, 5.0, 1e-9);
  assert_true(s5.safe && s5.known);
  // Sample count: grid points of 0.05 m within the 2.5 m radius (about pi 50^2).
  assert_true(std::abs(s5.samples - static_cast<int>(kPi * 50 * 50)) < 200);
  sil::SafetyConfig loose = c;
  loose.max_slope_deg = 12.0;
  assert_true(sil::judge_footprint(PlaneField(10.0, 30.0), 0, 0, loose).safe);  // limits are configurable
}

void test_judgement_boulder(void** /*state*/) {
  sil::Boulder big{4.0, 2.0, 0.6, 0.3}, small{4.0, 2.0, 0.3, 0.15};
  const CraterField with_big(bare_config(), {}, {big}), with_small(bare_config(), {}, {small});
  const sil::SafetyConfig c;
  const sil::FootprintJudgement jb = sil::judge_footprint(with_big, 4.5, 1.0, c);
  const sil::FootprintJudgement js = sil::judge_footprint(with_small, 4.5, 1.0, c);
  std::printf("   0.3 m boulder: roughness %.3f m slope %.3f deg -> %s; 0.15 m boulder: roughness %.3f -> %s\n",
              jb.roughness_m, jb.slope_deg, jb.reason.c_str(), js.roughness_m, js.reason.c_str());
  // The plane rises by the boulder's volume over the footprint area (2/3 pi r^2 h / (pi 2.5^2)).
  assert_true(jb.roughness_m > 0.29 && jb.roughness_m < 0.3);
  assert_false(jb.safe);
  assert_true(contains(jb.reason, "roughness"));
  assert_true(js.safe);
  // Outside the footprint (3 m away), the big boulder does not count.
  assert_true(sil::judge_footprint(with_big, 4.0 + 3.0 + 0.31, 2.0, c).safe);
}

/// The plant lands on a DEM of a 10 deg slope: touchdown on the sloped ground, judged unsafe in
/// the report; on the 5 deg one, safe.
void test_touchdown_report_on_slope(void** /*state*/) {
  for (double slope : {10.0, 5.0}) {
    cv::Mat m(201, 201, CV_32FC1);
    for (int i = 0; i < 201; ++i)
      for (int j = 0; j < 201; ++j) m.at<float>(i, j) = static_cast<float>(0.5 * (j - 100) * std::tan(slope * kDeg));
    const std::string tif = write_tiff(m);
    const std::string toml = write_text(dem_scenario(tif, 0.5, 1.0, "dem_edge_taper_m = 50\n"));
    const Scenario sc = sil::load_scenario(toml);
    unlink(toml.c_str());
    unlink(tif.c_str());
    sil::Plant p(sc);
    sil::PlantState x = p.state();
    const double e = 3.0;  // 6 px east of the centre: the ground is 3 tan(slope) m above the datum
    x.r_mci_m = p.terrain().frame().mci_from_local(e, 0.0, 3.0 * std::tan(slope * kDeg) + 4.0);
    x.v_mci_mps = Vec3::Zero();
    x.axis_mci = p.terrain().frame().up;
    p.set_state(x);
    NEAR(p.altitude_m(), 4.0, 1e-6);
    sil::LandingMonitor mon(sc, sil::LandingMonitor::gated_phase_names());
    sil::EngineCommand coast;
    coast.dir_mci = x.axis_mci;
    for (int i = 0; i < 200 && !p.touchdown().happened; ++i) p.step(coast, 0.02);
    assert_true(p.touchdown().happened);
    NEAR(p.terrain().altitude_m(p.touchdown().r_mcmf_m), 0.0, 1e-6);  // the terrain is Moon-fixed
    mon.finish(p);
    const sil::FootprintJudgement& j = mon.touchdown_judgement();
    const std::string json = mon.to_json();
    std::printf("   touchdown on %.0f deg: slope %.4f, roughness %.2e, %s\n", slope, j.slope_deg, j.roughness_m,
                j.reason.c_str());
    NEAR(j.slope_deg, slope, 0.01);
    assert_true(j.safe == (slope < 8.0));
    assert_true(contains(json, slope < 8.0 ? "\"safe\": true" : "\"safe\": false"));
    const size_t at = json.find("\"slope_deg\": ");
    assert_true(at != std::string::npos);
    NEAR(std::atof(json.c_str() + at + 13), j.slope_deg, 1e-8);
    assert_true(contains(json, "\"terrain_model\": \"dem\""));
  }
}

/// The plant's altitude and altimeter are above the true terrain below.
void test_plant_uses_terrain(void** /*state*/) {
  Scenario sc;
  sc.terrain.model = "craters";
  sc.sensors.alt_sigma_m = 0.0;
  sil::Plant p(sc);
  sil::NavSensor nav(sc);
  const sil::SiteFrame& fr = p.terrain().frame();
  sil::Rng rng(4);
  for (int k = 0; k < 50; ++k) {
    const double e = rng.uniform(-2000, 2000), n = rng.uniform(-2000, 2000), h = rng.uniform(1, 3000);
    const Vec3 r = fr.mci_from_local(e, n, h);
    const double ground = p.terrain().field().height_m(e, n);
    NEAR(p.terrain().height_m(r), -2641.0 + ground, 1e-6);
    NEAR(p.terrain().altitude_m(r), h - ground, 1e-6);
    sil::PlantState x = p.state();
    x.r_mci_m = r;
    NEAR(nav.measure(x, p.terrain()).altimeter_m, h - ground, 1e-6);
  }
  // The gnomonic map and its inverse agree; plane distance = surface distance near the site.
  double e = 0, n = 0;
  assert_true(fr.local_from_mci(fr.mci_from_local(1500.0, -800.0, 123.0), &e, &n));
  NEAR(e, 1500.0, 1e-7);
  NEAR(n, -800.0, 1e-7);
  const double arc = (fr.mci_from_local(1000.0, 0, 0) - fr.mci_from_local(0, 0, 0)).norm();
  NEAR(arc, 1000.0, 1e-3);
  assert_false(fr.local_from_mci(-fr.up, &e, &n));
  // Flat stays exactly flat (the default landing's numbers are unchanged).
  const Scenario flat;
  const sil::Terrain tf(flat);
  assert_true(tf.height_m(fr.mci_from_local(500, 500, 10)) == -2641.0);
  const sil::FootprintJudgement j = tf.judge(fr.mci_from_local(0, 0, 0), flat.safety);
  assert_true(j.safe && j.slope_deg == 0.0 && j.roughness_m == 0.0);
}

void test_terrain_scenario_errors(void** /*state*/) {
  struct Case {
    const char* text;
    int line;
    const char* fragment;
  };
  const Case cases[] = {
      {"[terrain]\nmodel = \"moon\"\n", 2, "terrain.model = \"moon\" unknown"},
      {"[terrain]\nmodel = \"craters\"\nsfd_slope = 0.5\n", 3, "terrain.sfd_slope"},
      {"[terrain]\nmodel = \"craters\"\ncrater_d_min_m = 10\ncrater_d_max_m = 5\n", 4, "terrain.crater_d_max_m"},
      {"[terrain]\nmodel = \"craters\"\nboulder_d_max_m = 5\n", 3, "terrain.boulder_d_max_m"},
      {"[terrain]\nmodel = \"craters\"\ndepth_ratio = -0.1\n", 3, "terrain.depth_ratio"},
      {"[terrain]\nseed = -3\n", 2, "non-negative integer"},
      {"[terrain]\nnosuch = 1\n", 2, "unknown key"},
      {"[camera]\nfine_res_m = 0\n", 2, "camera.fine_res_m"},
      {"[camera]\ncoarse_size_px = 0\n", 2, "camera.coarse_size_px"},
      {"[camera]\nnodata_fraction = 1.5\n", 2, "camera.nodata_fraction"},
      {"[safety]\nfootprint_m = 0\n", 2, "safety.footprint_m"},
      {"[safety]\nsample_m = 0.001\n", 2, "safety.sample_m"},
  };
  for (const Case& c : cases) {
    const std::string path = write_text(c.text);
    const std::string msg = thrown_message([&] { sil::load_scenario(path); });
    unlink(path.c_str());
    const std::string where = path + ":" + std::to_string(c.line) + ": ";
    if (msg.rfind(where, 0) != 0 || !contains(msg, c.fragment)) {
      print_error("case %s: message '%s', want prefix '%s' and '%s'\n", c.text, msg.c_str(), where.c_str(), c.fragment);
      fail();
    }
  }
  // A density so high that a grid cell would need more than 60 craters is refused in code too.
  sil::TerrainConfig t;
  t.model = "craters";
  t.crater_density_per_m2 = 1.0;
  t.sfd_slope = 3.0;  // lambda per cell = 6.25 K (1 - 2^-b) d^(2-b): grows for small craters when b > 2
  t.crater_d_min_m = 0.05;
  assert_true(contains(thrown_message([&] { CraterField f(t); }), "craters per grid cell"));
}

/// The shipped crater scenario: the default mission on crater terrain, seed 1.
void test_craters_toml(void** /*state*/) {
  const Scenario s = sil::load_scenario("sil/scenarios/craters.toml");
  const Scenario d = sil::load_scenario("sil/scenarios/default.toml");
  assert_true(s.terrain.model == "craters" && s.terrain.seed == 1);
  assert_true(d.terrain.model == "flat");
  assert_true(s.vehicle.mass_kg == d.vehicle.mass_kg && s.site.elevation_m == d.site.elevation_m);
  assert_true(s.hazard.coarse_east_m == d.hazard.coarse_east_m && s.sensors.seed == d.sensors.seed);
  const sil::Plant p(s);  // builds its terrain
  assert_false(p.terrain().is_flat());
}

}  // namespace

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_determinism),
      cmocka_unit_test(test_render_equals_point_queries),
      cmocka_unit_test(test_scale_consistency),
      cmocka_unit_test(test_isolated_crater),
      cmocka_unit_test(test_size_frequency_slope),
      cmocka_unit_test(test_boulders),
      cmocka_unit_test(test_mean_level),
      cmocka_unit_test(test_safe_fraction),
      cmocka_unit_test(test_dem_contest_tiff),
      cmocka_unit_test(test_contest_tiff_round_trip),
      cmocka_unit_test(test_real_dems),
      cmocka_unit_test(test_bad_dems),
      cmocka_unit_test(test_dem_nodata),
      cmocka_unit_test(test_camera_centred),
      cmocka_unit_test(test_camera_noise_and_nodata),
      cmocka_unit_test(test_timings),
      cmocka_unit_test(test_judgement_slope),
      cmocka_unit_test(test_judgement_boulder),
      cmocka_unit_test(test_touchdown_report_on_slope),
      cmocka_unit_test(test_plant_uses_terrain),
      cmocka_unit_test(test_terrain_scenario_errors),
      cmocka_unit_test(test_craters_toml),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
