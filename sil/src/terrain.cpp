// Flat terrain: a sphere at the site elevation, and the MCI latitude/longitude helpers.
#include <cmath>

#include "sil/plant.hpp"

namespace sil {

Vec3 unit_from_latlon(double lat_rad, double lon_rad) {
  const double c = std::cos(lat_rad);
  return Vec3(c * std::cos(lon_rad), c * std::sin(lon_rad), std::sin(lat_rad));
}

void latlon_from_vector(const Vec3& r, double* lat_rad, double* lon_rad) {
  *lat_rad = std::atan2(r.z(), std::hypot(r.x(), r.y()));
  *lon_rad = std::atan2(r.y(), r.x());
}

Terrain::Terrain(const Scenario& sc)
    : radius_m_(sc.moon.radius_m), site_elevation_m_(sc.site.elevation_m) {}

double Terrain::height_m(const Vec3& /*r_mci_m*/) const { return site_elevation_m_; }

double Terrain::altitude_m(const Vec3& r_mci_m) const {
  return r_mci_m.norm() - (radius_m_ + height_m(r_mci_m));
}

Vec3 Terrain::surface_normal(const Vec3& r_mci_m) const {
  const double n = r_mci_m.norm();
  if (!(n > 0.0)) return Vec3(0, 0, 1);  // the centre has no "up"; any unit vector will do
  return r_mci_m / n;
}

}  // namespace sil
