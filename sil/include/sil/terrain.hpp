// The true terrain of the plant: height fields in the site's tangent plane (flat, procedural
// crater fields, loaded DEMs), the site frame that maps MCI positions onto that plane, and the
// footprint judgement (plane-fit slope, roughness) of the brief's hazard criteria.
//
// One world at every scale: a height field is a pure function h(east, north) [m] above the
// datum (the scenario's site elevation), so every query, every camera map at any resolution and
// the touchdown judgement see the same ground. docs/terrain.md describes the models and numbers.
//
// Frames: the site frame has its origin at the site (lat, lon) on the datum sphere of radius
// R + site elevation; east, north, up are unit MCI vectors there. A position r maps to the
// plane by gnomonic projection of its direction (a straight line from the Moon's centre through
// r meets the tangent plane at (east, north)); the inverse is exact. Within 2 km of the site,
// plane distances equal surface distances to 1e-6 (relative).
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <array>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "sil/scenario.hpp"

namespace sil {

using Vec3 = Eigen::Vector3d;

/// Unit radial vector of a point at (lat, lon) [rad], MCI.
Vec3 unit_from_latlon(double lat_rad, double lon_rad);
/// Latitude and longitude [rad] of a (non-zero) MCI position.
void latlon_from_vector(const Vec3& r, double* lat_rad, double* lon_rad);

/// The site's tangent frame and the gnomonic map between MCI and the plane.
struct SiteFrame {
  explicit SiteFrame(const Scenario& sc);
  Vec3 up{0, 0, 1};     ///< [-] unit radial at the site, MCI
  Vec3 east{0, 1, 0};   ///< [-] unit local east at the site, MCI
  Vec3 north{1, 0, 0};  ///< [-] unit local north at the site, MCI
  double datum_radius_m = 0.0;  ///< [m] R + site elevation
  /// Plane coordinates [m] of the point below `r`. False (and 0, 0) when r is not in the
  /// hemisphere around the site (the plane does not reach it) or is the Moon's centre.
  bool local_from_mci(const Vec3& r_mci_m, double* east_m, double* north_m) const;
  /// The MCI point `height_m` above the datum sphere at plane coordinates (east, north).
  Vec3 mci_from_local(double east_m, double north_m, double height_m) const;
};

/// A regular grid in the site plane. Row 0 is the north edge, rows run to the south, columns
/// to the east; (east0_m, north0_m) is the centre of pixel (0, 0).
struct GridSpec {
  int rows = 0, cols = 0;
  double res_m = 1.0;   ///< [m/px]
  double east0_m = 0.0, north0_m = 0.0;
  double east_of(double col) const { return east0_m + col * res_m; }
  double north_of(double row) const { return north0_m - row * res_m; }
  /// size x size grid whose pixel (size/2, size/2) (integer division) is centred at (e, n).
  static GridSpec centred(double east_m, double north_m, int size, double res_m);
};

/// A terrain height field in the site plane.
class HeightField {
 public:
  virtual ~HeightField() = default;
  /// [m] height above the datum at plane coordinates (east, north): a pure function.
  virtual double height_m(double east_m, double north_m) const = 0;
  /// Is the height there measured (false: a DEM's no-data pixel or outside a DEM)?
  virtual bool known(double /*east_m*/, double /*north_m*/) const { return true; }
  /// Heights at the pixel centres of `spec` into a new CV_32FC1 matrix (NaN where not known).
  /// The default makes one height_m() per pixel; models may leave out features smaller than a
  /// pixel (their documentation says so).
  virtual cv::Mat render(const GridSpec& spec) const;
};

/// Flat ground at the datum.
class FlatField : public HeightField {
 public:
  double height_m(double, double) const override { return 0.0; }
  cv::Mat render(const GridSpec& spec) const override;
};

/// One crater (plane coordinates). Profile in x = r / R (R = diameter / 2):
///   x <= 1:       h = rim - depth (1 - x^2)          (paraboloid bowl; floor at rim - depth)
///   1 < x < e:    h = rim (x^-3 - e^-3) / (1 - e^-3)   (ejecta, McGetchin et al. 1973 falloff)
///   x >= e:       0                                  (e = ejecta_extent)
struct Crater {
  double east_m = 0, north_m = 0;
  double diameter_m = 0;
  double depth_m = 0;   ///< [m] rim crest to floor
  double rim_m = 0;     ///< [m] rim crest above the surroundings
  bool boulders = false;  ///< fresh and large: a boulder field on its walls, rim and ejecta
  uint64_t id = 0;      ///< seeds its boulders
};

/// One boulder: a half-ellipsoid h = height sqrt(1 - (d / (D/2))^2).
struct Boulder {
  double east_m = 0, north_m = 0;
  double diameter_m = 0;
  double height_m = 0;
};

/// Procedural crater field (model "craters"): power-law crater population in octave size
/// classes, each on its own hashed grid (cell = twice the reach of its largest crater, so a
/// query reads at most 2 x 2 cells per class), boulders around fresh craters on crater-local
/// 4 m cells, three regional undulations, and an offset so that the mean over the 2400 m square
/// centred at the site is 0. Deterministic in the seed. render() leaves out the craters and
/// boulders of the classes whose largest member is not wider than a pixel.
class CraterField : public HeightField {
 public:
  /// `extra_craters` / `extra_boulders` are added as given (tests build isolated features with
  /// crater_density_per_m2 = 0). Throws std::invalid_argument on parameters out of range.
  explicit CraterField(const TerrainConfig& cfg, std::vector<Crater> extra_craters = {},
                       std::vector<Boulder> extra_boulders = {});
  double height_m(double east_m, double north_m) const override;
  cv::Mat render(const GridSpec& spec) const override;
  /// Generated craters whose centres lie in the box (and the extra ones there), for analysis.
  std::vector<Crater> craters_in(double east_min_m, double east_max_m, double north_min_m,
                                 double north_max_m) const;
  /// Boulders (generated and extra) whose centres lie in the box.
  std::vector<Boulder> boulders_in(double east_min_m, double east_max_m, double north_min_m,
                                   double north_max_m) const;
  /// [m] subtracted from the raw sum so that the site-centred 2400 m square has mean 0.
  double mean_offset_m() const { return offset_m_; }
  /// [m] height of one crater's profile at distance r from its centre (the formula above).
  double crater_height_m(const Crater& c, double r_m) const;

  struct SizeClass {
    double d_lo_m, d_hi_m;  ///< [m] diameters in [d_lo, d_hi)
    double reach_m;         ///< [m] farthest influence of a crater of the class from its centre
    double cell_m;          ///< [m] hashed-grid cell
    double lambda_cell;     ///< [-] mean craters per cell
  };
  const std::vector<SizeClass>& classes() const { return classes_; }

 private:
  /// Visits every crater of class `k` in the cells overlapping the box; fn(const Crater&).
  template <class Fn>
  void for_each_crater(int k, double e0, double e1, double n0, double n1, Fn&& fn) const;
  /// Draws cell (ix, iy) of class `k`: fn(east, north, i, ud, uf) per crater i in draw order
  /// (its centre and the uniforms of its size and freshness).
  template <class Fn>
  void draw_cell(int k, int64_t ix, int64_t iy, Fn&& fn) const;
  /// The size, depth, rim, boulders and id of crater i of cell (ix, iy) of class k.
  /// With `with_id` false the id is left alone (it only seeds boulders; point queries draw it
  /// for the craters that carry them).
  void size_crater(int k, int64_t ix, int64_t iy, int i, double ud, double uf, Crater* c,
                   bool with_id = true) const;
  /// A crater of the point-query cache: centre drawn, sized on its first use.
  struct LazyCrater {
    Crater c;
    int64_t ix = 0, iy = 0;
    int i = 0;
    double ud = 0, uf = 0;
    bool sized = false;
  };
  /// The craters of the cells [ix0, ix1] x [iy0, iy1] of class `k` in for_each_crater's order
  /// (rows, then columns, then draw order), kept per class for the next query of the same block.
  /// Call with cache_mu_ held.
  std::vector<LazyCrater>& cached_block(int k, int64_t ix0, int64_t ix1, int64_t iy0, int64_t iy1) const;
  template <class Fn>
  void for_each_boulder(const Crater& c, double e0, double e1, double n0, double n1, Fn&& fn) const;
  double regional_m(double east_m, double north_m) const;
  double boulder_density(double x) const;
  double raw_height_m(double east_m, double north_m) const;
  void render_raw(const GridSpec& spec, cv::Mat* out) const;

  TerrainConfig cfg_;
  std::vector<SizeClass> classes_;
  std::vector<Crater> extra_craters_;
  std::vector<Boulder> extra_boulders_;
  double extent_inv3_ = 0;   ///< e^-3
  double boulder_reach_m_ = 0;  ///< [m] largest boulder radius
  double boulder_pow_lo_ = 0, boulder_pow_hi_ = 0;  ///< boulder_d_min^-3, boulder_d_max^-3 (size draws)
  struct Wave {
    double kx, ky, phase, amp_m;
  };
  Wave waves_[3] = {};
  double offset_m_ = 0;
  /// Per class, the same numbers for_each_crater used to recompute per cell: pow(d_lo, -b),
  /// pow(d_hi, -b) of the inverse CDF and exp(-lambda_cell) of the Poisson draw.
  struct ClassConst {
    double pow_lo, pow_hi, poisson_limit;
    uint64_t hash_head;  ///< hash_keys_head(seed, k) of the cells' hash_keys(seed, k, ix, iy)
  };
  std::vector<ClassConst> consts_;
  // Point queries (height_m) cache pure results only, so they return the same bits as without
  // it: per class a direct-mapped cache of the blocks of cells queries read (every crater of
  // the block, in draw order) and the last few (east, north) -> raw height results (the 6
  // sensor rays share their origin).
  // The mutex makes concurrent const queries safe.
  struct Block {
    bool set = false;
    int64_t ix0 = 0, ix1 = 0, iy0 = 0, iy1 = 0;
    std::vector<LazyCrater> craters;
  };
  struct Memo {
    double east_m = 0, north_m = 0, raw_m = 0;
    bool set = false;
  };
  static constexpr size_t kMemoSlots = 8;
  static constexpr size_t kBlockWays = 256;  ///< blocks kept per class (direct-mapped)
  mutable std::mutex cache_mu_;
  mutable std::vector<Block> blocks_;  ///< kBlockWays per class
  mutable std::array<Memo, kMemoSlots> memo_{};
  mutable size_t memo_next_ = 0;
};

/// A loaded DEM: heights in metres relative to the median of the measured pixels.
struct DemGrid {
  std::string path;
  int rows = 0, cols = 0;
  double res_m = 1.0;      ///< [m/px]
  cv::Mat rel_m;           ///< CV_64FC1: value * unit - median; no-data pixels filled from neighbours
  cv::Mat known;           ///< CV_8UC1: 1 measured, 0 no data
  double median_m = 0.0;   ///< [m] median of the measured values (after the unit)
  double min_m = 0.0, max_m = 0.0;  ///< [m] range of the measured values (after the unit)
  long nodata_count = 0;
};

/// Loads a single-channel TIFF (8/16-bit integer or 32/64-bit float) as a DEM. Throws
/// std::runtime_error with the reason (missing, unreadable/corrupt, more than one channel, too
/// small or too large, NaN/inf values, every pixel no-data, bad parameters).
std::shared_ptr<const DemGrid> load_dem(const std::string& path, double res_m, double unit_m,
                                        double nodata);

/// DEM terrain (model "dem"). Placement: pixel (rows/2, cols/2) is centred at the site; rows
/// run to the south, columns to the east; heights are the DEM's relative to its median (so the
/// median is at the site elevation), bilinear between pixel centres. Outside the pixel centres
/// the height is the nearest edge value, blended to 0 (the median) with a smoothstep over
/// `edge_taper_m`, flat beyond; it is not "known" there. No-data pixels are filled (iterated
/// neighbour means) for the height and are not "known".
class DemField : public HeightField {
 public:
  DemField(std::shared_ptr<const DemGrid> dem, double edge_taper_m);
  double height_m(double east_m, double north_m) const override;
  bool known(double east_m, double north_m) const override;
  const DemGrid& grid() const { return *dem_; }
  /// Plane coordinates of the centre of pixel (row, col).
  double east_of_col(double col) const;
  double north_of_row(double row) const;

 private:
  std::shared_ptr<const DemGrid> dem_;
  double taper_m_;
};

/// Outcome of the footprint judgement.
struct FootprintJudgement {
  double slope_deg = 0.0;    ///< [deg] slope of the least-squares plane
  double roughness_m = 0.0;  ///< [m] largest |vertical departure| of a sample from the plane
  bool known = true;         ///< every sample known
  bool safe = false;         ///< known, slope <= max, roughness <= max
  int samples = 0;
  std::string reason;        ///< "safe", or what failed
};

/// Judges the footprint circle centred at (east, north) with the criteria of `c`: samples on a
/// grid of c.sample_m inside the circle, plane z = a e + b n + c by least squares.
FootprintJudgement judge_footprint(const HeightField& field, double east_m, double north_m,
                                   const SafetyConfig& c);

/// Builds the scenario's height field (flat, craters or dem; a dem not yet loaded is loaded).
std::shared_ptr<const HeightField> make_height_field(const Scenario& sc);

/// The terrain the plant owns: the site frame and its height field. Copies share the field.
class Terrain {
 public:
  explicit Terrain(const Scenario& sc);
  /// [m] terrain height above the mean radius below the point `r` (MCI).
  double height_m(const Vec3& r_mci_m) const;
  /// [m] height of `r` above the terrain directly below it (along the radial).
  double altitude_m(const Vec3& r_mci_m) const;
  /// [-] local up (unit) below `r`: the radial direction (the local vertical of gravity). The
  /// ground's own tilt is judged over the footprint (judge()), not from a point normal.
  Vec3 surface_normal(const Vec3& r_mci_m) const;
  /// Footprint judgement at the point below `r`.
  FootprintJudgement judge(const Vec3& r_mci_m, const SafetyConfig& c) const;
  const SiteFrame& frame() const { return frame_; }
  const HeightField& field() const { return *field_; }
  double datum_m() const { return site_elevation_m_; }  ///< [m] site elevation
  bool is_flat() const { return flat_; }

 private:
  double radius_m_;
  double site_elevation_m_;
  SiteFrame frame_;
  std::shared_ptr<const HeightField> field_;
  bool flat_;
};

}  // namespace sil
