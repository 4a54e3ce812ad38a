// Procedural crater field (terrain model "craters"); see sil/terrain.hpp and docs/terrain.md.
//
// Population: cumulative N(>D) = K D^-b per m^2 (K = crater_density_per_m2, b = sfd_slope),
// split into octave size classes [d, 2d) from crater_d_min_m to crater_d_max_m. Class k lives on
// its own square grid of cell = 2 x reach (reach = ejecta_extent x the class's largest radius,
// plus the largest boulder radius when the class can carry boulders). A cell's craters come
// from Rng(hash(seed, k, cell x, cell y)): a Poisson count of mean K (d^-b - (2d)^-b) cell^2,
// then per crater four uniforms: east, north in the cell, D by the inverse of the truncated
// power law, freshness f. Depth = depth_ratio q D and rim = rim_ratio q D with
// q = min_freshness + (1 - min_freshness) f; the freshest fifth (f >= 0.8) of the craters at
// least boulder_crater_min_d_m wide carry boulders.
//
// Boulders of a crater: on a 4 m grid aligned with the crater centre, a cell at x = r / R from
// the centre holds a Poisson number of mean rho(x) 16 m^2 with rho = boulder_density_per_m2 on
// 0.5 <= x <= 1 (walls, rim), rho x^-3 out to the ejecta extent, 0 elsewhere; each boulder from
// Rng(hash(crater id, cell)): position, D from N(>D) ~ D^-3 in [boulder_d_min, boulder_d_max]
// (lunar boulder populations have cumulative slopes of about -2.5 to -3.5), height 0.3-0.5 D.
//
// Regional slopes: three plane waves of wavelengths 0.7, 1 and 1.4 x regional_wavelength_m,
// seeded directions and phases, each with the steepest slope regional_slope_deg.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sil/rng.hpp"
#include "sil/terrain.hpp"

namespace sil {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr int kMaxClasses = 40;            ///< octave classes (fixed bound; 2^40 covers any range)
constexpr int kMaxCratersPerCell = 512;    ///< Poisson cap (the validated lambda is <= 60)
constexpr int kMaxBouldersPerCell = 64;    ///< Poisson cap (density <= 1 m^-2 validated: lambda <= 16)
constexpr double kBoulderCell_m = 4.0;     ///< [m] crater-local boulder grid
constexpr double kBoulderSfdSlope = 3.0;   ///< [-] cumulative slope of the boulder sizes
constexpr double kFreshWithBoulders = 0.8; ///< [-] freshness above which a crater has boulders
constexpr double kBoulderInner = 0.5;      ///< [R] boulders from half the radius outward
constexpr double kMeanBox_m = 2400.0;      ///< [m] the mean-level square (the coarse image area)
constexpr int kMeanGrid = 240;             ///< [px] samples per side of that square (10 m)
constexpr uint64_t kBoulderSalt = 0xB01D3125ULL;
constexpr uint64_t kWaveSalt = 0x5107E5ULL;

/// floor(x / cell) as an integer: the value of static_cast<int64_t>(std::floor(x_m / cell_m)) for
/// every quotient an int64_t holds, without the library call (point queries make ~50 a query).
int64_t cell_index(double x_m, double cell_m) {
  const double q = x_m / cell_m;
  const int64_t t = static_cast<int64_t>(q);  // truncated toward 0
  return static_cast<double>(t) > q ? t - 1 : t;
}

/// Inverse CDF of N(>D) ~ D^-b truncated to [lo, hi): D for the uniform u in [0, 1), with
/// a = lo^-b and c = hi^-b precomputed by the caller.
double power_law_ac(double a, double c, double b, double u) { return std::pow(a - u * (a - c), -1.0 / b); }

/// Slot of cell (k, ix, iy) in a direct-mapped cache of `slots` (a power of 2) entries.
size_t cell_slot(int k, int64_t ix, int64_t iy, size_t slots) {
  const uint64_t h = (static_cast<uint64_t>(ix) * 0x9E3779B97F4A7C15ULL) ^
                     (static_cast<uint64_t>(iy) * 0xC2B2AE3D27D4EB4FULL) ^
                     (static_cast<uint64_t>(k) * 0x165667B19E3779F9ULL);
  return static_cast<size_t>((h ^ (h >> 29)) & (slots - 1));
}

/// Pixel index range [i0, i1] of positions p = p0 + i res within [lo, hi], clipped to [0, n-1].
void pixel_range(double p0, double res, double lo, double hi, int n, int* i0, int* i1) {
  const double a = std::ceil((lo - p0) / res), b = std::floor((hi - p0) / res);
  *i0 = static_cast<int>(std::max(0.0, a));
  *i1 = static_cast<int>(std::min(static_cast<double>(n - 1), b));
}

void validate(const TerrainConfig& t) {
  Scenario s;
  s.terrain = t;
  s.terrain.model = "craters";
  validate_scenario(s);  // the same range checks as a scenario file (std::runtime_error)
}

}  // namespace

CraterField::CraterField(const TerrainConfig& cfg, std::vector<Crater> extra_craters,
                         std::vector<Boulder> extra_boulders)
    : cfg_(cfg), extra_craters_(std::move(extra_craters)), extra_boulders_(std::move(extra_boulders)) {
  validate(cfg_);
  extent_inv3_ = std::pow(cfg_.ejecta_extent, -3.0);
  boulder_reach_m_ = 0.5 * cfg_.boulder_d_max_m;
  boulder_pow_lo_ = std::pow(cfg_.boulder_d_min_m, -kBoulderSfdSlope);
  boulder_pow_hi_ = std::pow(cfg_.boulder_d_max_m, -kBoulderSfdSlope);
  const bool any_boulders = cfg_.boulder_density_per_m2 > 0.0;
  double d = cfg_.crater_d_min_m;
  for (int k = 0; k < kMaxClasses && d < cfg_.crater_d_max_m && cfg_.crater_density_per_m2 > 0.0; ++k) {
    SizeClass c;
    c.d_lo_m = d;
    c.d_hi_m = std::min(2.0 * d, cfg_.crater_d_max_m);
    const bool can_boulder = any_boulders && c.d_hi_m > cfg_.boulder_crater_min_d_m;
    c.reach_m = cfg_.ejecta_extent * 0.5 * c.d_hi_m + (can_boulder ? boulder_reach_m_ : 0.0);
    c.cell_m = 2.0 * c.reach_m;
    const double per_m2 = cfg_.crater_density_per_m2 *
                          (std::pow(c.d_lo_m, -cfg_.sfd_slope) - std::pow(c.d_hi_m, -cfg_.sfd_slope));
    c.lambda_cell = per_m2 * c.cell_m * c.cell_m;
    if (c.lambda_cell > 60.0) {
      throw std::runtime_error("terrain.crater_density_per_m2 = " + std::to_string(cfg_.crater_density_per_m2) +
                               " out of range: gives " + std::to_string(c.lambda_cell) +
                               " craters per grid cell (at most 60; lower the density or raise crater_d_min_m)");
    }
    classes_.push_back(c);
    consts_.push_back({std::pow(c.d_lo_m, -cfg_.sfd_slope), std::pow(c.d_hi_m, -cfg_.sfd_slope),
                       std::exp(-c.lambda_cell), hash_keys_head(cfg_.seed, static_cast<uint64_t>(k))});
    d = c.d_hi_m;
  }
  // Regional undulations (independent of the crater stream).
  Rng rng(hash_keys(cfg_.seed, kWaveSalt));
  const double lambdas[3] = {0.7, 1.0, 1.4};
  for (int w = 0; w < 3; ++w) {
    const double lam = lambdas[w] * cfg_.regional_wavelength_m;
    const double dir = 2.0 * kPi * rng.uniform();
    const double k = 2.0 * kPi / lam;
    waves_[w].kx = k * std::cos(dir);
    waves_[w].ky = k * std::sin(dir);
    waves_[w].phase = 2.0 * kPi * rng.uniform();
    waves_[w].amp_m = std::tan(cfg_.regional_slope_deg * kDeg) / k;
  }
  blocks_.resize(classes_.size() * kBlockWays);
  // Mean level: the raw mean over the 2400 m square at the site (10 m samples) becomes 0.
  offset_m_ = 0.0;
  cv::Mat raw;
  render_raw(GridSpec::centred(0.0, 0.0, kMeanGrid, kMeanBox_m / kMeanGrid), &raw);
  offset_m_ = cv::mean(raw)[0];
}

double CraterField::crater_height_m(const Crater& c, double r_m) const {
  const double radius = 0.5 * c.diameter_m;
  const double x = r_m / radius;
  if (x <= 1.0) return c.rim_m - c.depth_m * (1.0 - x * x);
  if (x >= cfg_.ejecta_extent) return 0.0;
  return c.rim_m * (1.0 / (x * x * x) - extent_inv3_) / (1.0 - extent_inv3_);
}

double CraterField::boulder_density(double x) const {
  if (x < kBoulderInner || x >= cfg_.ejecta_extent) return 0.0;
  if (x <= 1.0) return cfg_.boulder_density_per_m2;
  return cfg_.boulder_density_per_m2 / (x * x * x);
}

double CraterField::regional_m(double east_m, double north_m) const {
  double h = 0.0;
  for (const Wave& w : waves_) h += w.amp_m * std::sin(w.kx * east_m + w.ky * north_m + w.phase);
  return h;
}

void CraterField::size_crater(int k, int64_t ix, int64_t iy, int i, double ud, double uf, Crater* c,
                              bool with_id) const {
  const ClassConst& cc = consts_[static_cast<size_t>(k)];
  const double fresh_min = cfg_.min_freshness;
  c->diameter_m = power_law_ac(cc.pow_lo, cc.pow_hi, cfg_.sfd_slope, ud);
  const double q = fresh_min + (1.0 - fresh_min) * uf;
  c->depth_m = cfg_.depth_ratio * q * c->diameter_m;
  c->rim_m = cfg_.rim_ratio * q * c->diameter_m;
  c->boulders = uf >= kFreshWithBoulders && c->diameter_m >= cfg_.boulder_crater_min_d_m &&
                cfg_.boulder_density_per_m2 > 0.0;
  if (!with_id && !c->boulders) return;
  c->id = hash_keys(cfg_.seed ^ kBoulderSalt, static_cast<uint64_t>(k),
                    hash_keys(static_cast<uint64_t>(ix), static_cast<uint64_t>(iy)), static_cast<uint64_t>(i));
}

template <class Fn>
void CraterField::draw_cell(int k, int64_t ix, int64_t iy, Fn&& fn) const {
  const SizeClass& sc = classes_[static_cast<size_t>(k)];
  const ClassConst& cc = consts_[static_cast<size_t>(k)];
  Rng rng(hash_keys_rest(cc.hash_head, static_cast<uint64_t>(ix), static_cast<uint64_t>(iy)));  // = hash_keys(seed, k, ix, iy)
  const int count = rng.poisson_below(cc.poisson_limit, kMaxCratersPerCell);
  for (int i = 0; i < count; ++i) {
    const double ue = rng.uniform(), un = rng.uniform(), ud = rng.uniform(), uf = rng.uniform();
    fn((static_cast<double>(ix) + ue) * sc.cell_m, (static_cast<double>(iy) + un) * sc.cell_m, i, ud, uf);
  }
}

template <class Fn>
void CraterField::for_each_crater(int k, double e0, double e1, double n0, double n1, Fn&& fn) const {
  const SizeClass& sc = classes_[static_cast<size_t>(k)];
  const int64_t ix0 = cell_index(e0, sc.cell_m), ix1 = cell_index(e1, sc.cell_m);
  const int64_t iy0 = cell_index(n0, sc.cell_m), iy1 = cell_index(n1, sc.cell_m);
  for (int64_t iy = iy0; iy <= iy1; ++iy) {
    for (int64_t ix = ix0; ix <= ix1; ++ix) {
      draw_cell(k, ix, iy, [&](double east, double north, int i, double ud, double uf) {
        if (east < e0 || east > e1 || north < n0 || north > n1) return;
        Crater c;
        c.east_m = east;
        c.north_m = north;
        size_crater(k, ix, iy, i, ud, uf, &c);
        fn(c);
      });
    }
  }
}

template <class Fn>
void CraterField::for_each_boulder(const Crater& c, double e0, double e1, double n0, double n1, Fn&& fn) const {
  const double radius = 0.5 * c.diameter_m;
  const double outer = cfg_.ejecta_extent * radius;
  // Cells of the crater-local grid that overlap the box and the ejecta disc.
  const double lo_e = std::max(e0, c.east_m - outer - boulder_reach_m_) - c.east_m;
  const double hi_e = std::min(e1, c.east_m + outer + boulder_reach_m_) - c.east_m;
  const double lo_n = std::max(n0, c.north_m - outer - boulder_reach_m_) - c.north_m;
  const double hi_n = std::min(n1, c.north_m + outer + boulder_reach_m_) - c.north_m;
  if (lo_e > hi_e || lo_n > hi_n) return;
  const int64_t jx0 = cell_index(lo_e, kBoulderCell_m), jx1 = cell_index(hi_e, kBoulderCell_m);
  const int64_t jy0 = cell_index(lo_n, kBoulderCell_m), jy1 = cell_index(hi_n, kBoulderCell_m);
  for (int64_t jy = jy0; jy <= jy1; ++jy) {
    for (int64_t jx = jx0; jx <= jx1; ++jx) {
      const double xc = std::hypot((static_cast<double>(jx) + 0.5) * kBoulderCell_m,
                                   (static_cast<double>(jy) + 0.5) * kBoulderCell_m) / radius;
      const double rho = boulder_density(xc);
      if (!(rho > 0.0)) continue;
      Rng rng(hash_keys(c.id, static_cast<uint64_t>(jx), static_cast<uint64_t>(jy)));
      const int count = rng.poisson(rho * kBoulderCell_m * kBoulderCell_m, kMaxBouldersPerCell);
      for (int i = 0; i < count; ++i) {
        const double ue = rng.uniform(), un = rng.uniform(), ud = rng.uniform(), uh = rng.uniform();
        Boulder bo;
        bo.east_m = c.east_m + (static_cast<double>(jx) + ue) * kBoulderCell_m;
        bo.north_m = c.north_m + (static_cast<double>(jy) + un) * kBoulderCell_m;
        if (bo.east_m < e0 || bo.east_m > e1 || bo.north_m < n0 || bo.north_m > n1) continue;
        bo.diameter_m = power_law_ac(boulder_pow_lo_, boulder_pow_hi_, kBoulderSfdSlope, ud);
        bo.height_m = bo.diameter_m * (0.3 + 0.2 * uh);
        fn(bo);
      }
    }
  }
}

std::vector<CraterField::LazyCrater>& CraterField::cached_block(int k, int64_t ix0, int64_t ix1, int64_t iy0,
                                                    int64_t iy1) const {
  Block& b = blocks_[static_cast<size_t>(k) * kBlockWays + cell_slot(0, ix0, iy0, kBlockWays)];
  if (!b.set || b.ix0 != ix0 || b.ix1 != ix1 || b.iy0 != iy0 || b.iy1 != iy1) {
    b.set = true;
    b.ix0 = ix0;
    b.ix1 = ix1;
    b.iy0 = iy0;
    b.iy1 = iy1;
    b.craters.clear();
    for (int64_t iy = iy0; iy <= iy1; ++iy) {
      for (int64_t ix = ix0; ix <= ix1; ++ix) {
        draw_cell(k, ix, iy, [&](double east, double north, int i, double ud, double uf) {
          LazyCrater lc;
          lc.c.east_m = east;
          lc.c.north_m = north;
          lc.ix = ix;
          lc.iy = iy;
          lc.i = i;
          lc.ud = ud;
          lc.uf = uf;
          b.craters.push_back(lc);
        });
      }
    }
  }
  return b.craters;
}

double CraterField::raw_height_m(double e, double n) const {
  const std::lock_guard<std::mutex> lock(cache_mu_);
  for (const Memo& m : memo_) {
    if (m.set && m.east_m == e && m.north_m == n && std::signbit(m.east_m) == std::signbit(e) &&
        std::signbit(m.north_m) == std::signbit(n)) {
      return m.raw_m;
    }
  }
  double h = regional_m(e, n);
  const double rb = boulder_reach_m_;
  for (int k = 0; k < static_cast<int>(classes_.size()); ++k) {
    const SizeClass& sc = classes_[static_cast<size_t>(k)];
    const double reach = sc.reach_m;
    // The cells and the centre box of for_each_crater(k, e - reach, e + reach, ...), from the cache.
    const double e0 = e - reach, e1 = e + reach, n0 = n - reach, n1 = n + reach;
    const int64_t ix0 = cell_index(e0, sc.cell_m), ix1 = cell_index(e1, sc.cell_m);
    const int64_t iy0 = cell_index(n0, sc.cell_m), iy1 = cell_index(n1, sc.cell_m);
    auto visit = [&](const Crater& c) {
      const double de = e - c.east_m, dn = n - c.north_m;
      const double r2 = de * de + dn * dn;
      const double outer = cfg_.ejecta_extent * 0.5 * c.diameter_m;
      if (r2 < outer * outer) h += crater_height_m(c, std::sqrt(r2));
      if (c.boulders) {
        for_each_boulder(c, e - rb, e + rb, n - rb, n + rb, [&](const Boulder& bo) {
          const double be = e - bo.east_m, bn = n - bo.north_m;
          const double q = (be * be + bn * bn) / (0.25 * bo.diameter_m * bo.diameter_m);
          if (q < 1.0) h += bo.height_m * std::sqrt(1.0 - q);
        });
      }
    };
    for (LazyCrater& lc : cached_block(k, ix0, ix1, iy0, iy1)) {
      if (lc.c.east_m < e0 || lc.c.east_m > e1 || lc.c.north_m < n0 || lc.c.north_m > n1) continue;
      if (!lc.sized) {  // sized once, on its first visit (the draws for_each_crater would make)
        size_crater(k, lc.ix, lc.iy, lc.i, lc.ud, lc.uf, &lc.c, false);
        lc.sized = true;
      }
      visit(lc.c);
    }
  }
  for (const Crater& c : extra_craters_) h += crater_height_m(c, std::hypot(e - c.east_m, n - c.north_m));
  for (const Boulder& bo : extra_boulders_) {
    const double be = e - bo.east_m, bn = n - bo.north_m;
    const double q = (be * be + bn * bn) / (0.25 * bo.diameter_m * bo.diameter_m);
    if (q < 1.0) h += bo.height_m * std::sqrt(1.0 - q);
  }
  memo_[memo_next_] = Memo{e, n, h, true};
  memo_next_ = (memo_next_ + 1) % kMemoSlots;
  return h;
}

double CraterField::height_m(double east_m, double north_m) const {
  return raw_height_m(east_m, north_m) - offset_m_;
}

namespace {

/// Adds a crater's profile to the pixels of `out` within its ejecta disc.
template <class Profile>
void splat_disc(const GridSpec& g, double ce, double cn, double outer, cv::Mat* out, Profile&& profile) {
  int j0 = 0, j1 = -1, i0 = 0, i1 = -1;
  pixel_range(g.east0_m, g.res_m, ce - outer, ce + outer, g.cols, &j0, &j1);
  // Rows: north = north0 - i res, so i = (north0 - north) / res.
  pixel_range(-g.north0_m, g.res_m, -(cn + outer), -(cn - outer), g.rows, &i0, &i1);
  const double outer2 = outer * outer;
  for (int i = i0; i <= i1; ++i) {
    float* row = out->ptr<float>(i);
    const double dn = g.north_of(i) - cn;
    const double dn2 = dn * dn;
    if (dn2 >= outer2) continue;
    for (int j = j0; j <= j1; ++j) {
      const double de = g.east_of(j) - ce;
      const double r2 = de * de + dn2;
      if (r2 < outer2) row[j] += static_cast<float>(profile(r2));
    }
  }
}

}  // namespace

void CraterField::render_raw(const GridSpec& g, cv::Mat* out) const {
  out->create(g.rows, g.cols, CV_32FC1);
  // Regional waves, separably: sin(a + b) = sin a cos b + cos a sin b.
  out->setTo(0.0f);
  std::vector<double> se(static_cast<size_t>(g.cols)), ce(se.size());
  std::vector<double> sn(static_cast<size_t>(g.rows)), cn(sn.size());
  for (const Wave& w : waves_) {
    for (int j = 0; j < g.cols; ++j) {
      se[static_cast<size_t>(j)] = std::sin(w.kx * g.east_of(j));
      ce[static_cast<size_t>(j)] = std::cos(w.kx * g.east_of(j));
    }
    for (int i = 0; i < g.rows; ++i) {
      sn[static_cast<size_t>(i)] = std::sin(w.ky * g.north_of(i) + w.phase);
      cn[static_cast<size_t>(i)] = std::cos(w.ky * g.north_of(i) + w.phase);
    }
    for (int i = 0; i < g.rows; ++i) {
      float* row = out->ptr<float>(i);
      const double a = w.amp_m * cn[static_cast<size_t>(i)], b = w.amp_m * sn[static_cast<size_t>(i)];
      for (int j = 0; j < g.cols; ++j) {
        row[j] += static_cast<float>(a * se[static_cast<size_t>(j)] + b * ce[static_cast<size_t>(j)]);
      }
    }
  }
  const double e_min = g.east_of(0), e_max = g.east_of(g.cols - 1);
  const double n_max = g.north_of(0), n_min = g.north_of(g.rows - 1);
  const double rb = boulder_reach_m_;
  auto boulder_profile = [](const Boulder& bo) {
    const double inv_r2 = 1.0 / (0.25 * bo.diameter_m * bo.diameter_m);
    return [inv_r2, h = bo.height_m](double r2) {
      const double q = r2 * inv_r2;
      return q < 1.0 ? h * std::sqrt(1.0 - q) : 0.0;
    };
  };
  for (int k = 0; k < static_cast<int>(classes_.size()); ++k) {
    const SizeClass& sc = classes_[static_cast<size_t>(k)];
    if (sc.d_hi_m <= g.res_m) continue;  // every crater of the class is sub-pixel
    const double reach = sc.reach_m;
    for_each_crater(k, e_min - reach, e_max + reach, n_min - reach, n_max + reach, [&](const Crater& c) {
      const double outer = cfg_.ejecta_extent * 0.5 * c.diameter_m;
      splat_disc(g, c.east_m, c.north_m, outer, out, [&](double r2) { return crater_height_m(c, std::sqrt(r2)); });
      if (c.boulders && cfg_.boulder_d_max_m > g.res_m) {
        for_each_boulder(c, e_min - rb, e_max + rb, n_min - rb, n_max + rb, [&](const Boulder& bo) {
          if (bo.diameter_m <= g.res_m) return;  // sub-pixel
          splat_disc(g, bo.east_m, bo.north_m, 0.5 * bo.diameter_m, out, boulder_profile(bo));
        });
      }
    });
  }
  for (const Crater& c : extra_craters_) {
    splat_disc(g, c.east_m, c.north_m, cfg_.ejecta_extent * 0.5 * c.diameter_m, out,
               [&](double r2) { return crater_height_m(c, std::sqrt(r2)); });
  }
  for (const Boulder& bo : extra_boulders_) {
    splat_disc(g, bo.east_m, bo.north_m, 0.5 * bo.diameter_m, out, boulder_profile(bo));
  }
}

cv::Mat CraterField::render(const GridSpec& spec) const {
  cv::Mat out;
  render_raw(spec, &out);
  out -= static_cast<float>(offset_m_);
  return out;
}

std::vector<Crater> CraterField::craters_in(double e0, double e1, double n0, double n1) const {
  std::vector<Crater> out;
  for (int k = 0; k < static_cast<int>(classes_.size()); ++k) {
    for_each_crater(k, e0, e1, n0, n1, [&](const Crater& c) { out.push_back(c); });
  }
  for (const Crater& c : extra_craters_) {
    if (c.east_m >= e0 && c.east_m <= e1 && c.north_m >= n0 && c.north_m <= n1) out.push_back(c);
  }
  return out;
}

std::vector<Boulder> CraterField::boulders_in(double e0, double e1, double n0, double n1) const {
  std::vector<Boulder> out;
  for (int k = 0; k < static_cast<int>(classes_.size()); ++k) {
    const double reach = classes_[static_cast<size_t>(k)].reach_m;
    for_each_crater(k, e0 - reach, e1 + reach, n0 - reach, n1 + reach, [&](const Crater& c) {
      if (c.boulders) for_each_boulder(c, e0, e1, n0, n1, [&](const Boulder& bo) { out.push_back(bo); });
    });
  }
  for (const Boulder& bo : extra_boulders_) {
    if (bo.east_m >= e0 && bo.east_m <= e1 && bo.north_m >= n0 && bo.north_m <= n1) out.push_back(bo);
  }
  return out;
}

}  // namespace sil
