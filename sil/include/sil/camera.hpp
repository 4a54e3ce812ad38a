// Camera/lidar model: the elevation map of the true terrain under the lander, where it really is.
//
// Orientation (every map): row 0 is the north edge, rows run to the south, columns to the east,
// axes parallel to the site frame's east/north (sil/terrain.hpp). Pixel (rows/2, cols/2)
// (integer division; 1150, 1150 for 2300 x 2300) is centred on the point straight below the
// lander. Values are heights [m] above `datum_m` (the site elevation; value + datum_m = height
// above the mean radius), float32, NaN where there is no data. The map is the true terrain at
// the pixel centres (features smaller than a pixel left out: a pixel averages them away) plus
// seeded Gaussian noise, isolated no-data pixels and no-data discs ([camera] of the scenario).
//
// Frame: the map lives on the rotating body. Every position here is Moon-fixed (MCMF, the
// terrain's frame, = MCI at t = 0; sil/moon_frame.hpp): the caller gives the lander's MCMF
// position at the capture (Plant::position_mcmf_m), and `centre_mci_m` / `pixel_mci` keep their
// names (the map message's field) but are MCMF points. With a non-rotating Moon MCMF = MCI.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "sil/scenario.hpp"
#include "sil/terrain.hpp"

namespace sil {

enum class MapKind { Coarse, Fine };  ///< at 2.4 km (2300 px at 1 m) / hovering at 100 m (1000 px at 0.1 m)

struct ElevationMap {
  cv::Mat height_m;           ///< CV_32FC1 rows x cols: height above datum_m [m]; NaN = no data
  GridSpec grid;              ///< the pixel grid in the site plane
  int centre_row = 0, centre_col = 0;        ///< the pixel below the lander (rows/2, cols/2)
  double centre_east_m = 0, centre_north_m = 0;  ///< [m] its centre in the site plane
  Vec3 centre_mci_m{0, 0, 0}; ///< [m] that point on the datum sphere, Moon-fixed (MCMF; see the file comment)
  double datum_m = 0;         ///< [m] site elevation above the mean radius
  double lander_altitude_m = 0;  ///< [m] true height of the lander above the terrain below it
  uint64_t capture_index = 0; ///< 0 for the camera's first map, then 1, 2, ...
  /// [m] Moon-fixed (MCMF) point `height_m` above the datum at fractional pixel (row, col).
  Vec3 pixel_mci(const SiteFrame& f, double row, double col, double height_m = 0.0) const;
  /// [m] east / north offsets of pixel (row, col) from the map centre (site-frame axes).
  double east_offset_m(double col) const { return (col - centre_col) * grid.res_m; }
  double north_offset_m(double row) const { return -(row - centre_row) * grid.res_m; }
};

class Camera {
 public:
  explicit Camera(const Scenario& sc);
  /// The coarse or fine map of the scenario's [camera] section.
  ElevationMap capture(MapKind kind, const Vec3& lander_r_mcmf_m, const Terrain& terrain);
  /// A size x size map at res_m with noise sigma noise_m (and the scenario's no-data settings).
  /// Throws std::invalid_argument on size < 1 or > 20000, res <= 0, noise < 0, and
  /// std::runtime_error when the lander is not above the site's hemisphere.
  ElevationMap capture(const Vec3& lander_r_mcmf_m, const Terrain& terrain, int size_px, double res_m,
                       double noise_m);

 private:
  CameraConfig cfg_;
  uint64_t count_ = 0;
};

/// Writes `height_m` (finite values only) as a contest-format 8-bit greyscale TIFF: grey level =
/// round((h - min) / unit_m). Returns the height [m] of grey level 0 (the map's minimum).
/// Throws std::runtime_error on NaN, a range wider than 255 levels, or a write failure.
double save_contest_tiff(const cv::Mat& height_m, const std::string& path, double unit_m);

}  // namespace sil
