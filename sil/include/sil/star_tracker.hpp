// Star tracker (docs/sensors.md): the measured attitude q_mci_b at rate_hz, valid only at its samples and
// outside its outage. Measurement: q_meas = q_true (x) exp(delta / 2), delta a body-frame rotation
// vector of independent Gaussians (sigma_arcsec about x_B, y_B; roll_sigma_arcsec about z_B). The
// measured quaternion keeps the truth's sign (q_meas . q_true > 0).
#pragma once

#include <Eigen/Geometry>

#include "sil/rng.hpp"
#include "sil/sensor_config.hpp"

namespace sil {

using Quat = Eigen::Quaterniond;

struct StarTrackerSample {
  double t_s = 0.0;                    ///< [s] time of validity
  Quat q_mci_b = Quat::Identity();     ///< [-] measured attitude (identity when invalid)
  bool valid = false;                  ///< a sample at this step, outside the outage
};

class StarTracker {
 public:
  /// Throws std::invalid_argument for a rate or a sigma that is not finite and > 0 (>= 0 for sigmas).
  explicit StarTracker(const StarTrackerConfig& cfg);
  /// Call every step with the step's time (non-decreasing) and the true attitude. A sample is due at
  /// t = 0, 1/rate, 2/rate, ...: at the first step at or after each (1e-9 s slack). Noise is drawn
  /// for every due sample, also inside an outage (the stream does not depend on the outage).
  StarTrackerSample measure(double t_s, const Quat& q_true);

 private:
  StarTrackerConfig cfg_;
  Rng rng_;
  double period_s_;
  long long next_ = 0;  ///< index of the next due sample
};

}  // namespace sil
