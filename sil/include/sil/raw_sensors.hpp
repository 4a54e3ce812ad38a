// The raw sensor suite of the plant in one place (issue 12, docs/sensors.md): it follows the plant step by
// step (the attitude observer, the true IMU integrals) and measures with every model. Not wired
// into SIL_SENSORS yet: the wiring step calls initial() at t = 0 and step() after each
// Plant::step, and copies RawMeasurements into the new message (docs/sensors.md lists the fields).
#pragma once

#include "sil/attitude.hpp"
#include "sil/imu.hpp"
#include "sil/plant.hpp"
#include "sil/range_sensor.hpp"
#include "sil/star_tracker.hpp"
#include "sil/uplink.hpp"
#include "sil/velocimeter.hpp"

namespace sil {

/// One step's measurements, each with its own time tag and validity.
struct RawMeasurements {
  ImuSample imu;
  StarTrackerSample star;
  RangeSample range;
  VelocimeterSample vel;
};

/// The true specific-force and rotation integrals of the plant step that took `before` to the
/// plant's current state (sil/imu.hpp), in body axes of the attitude after the step.
struct ImuTruth {
  Vec3 dv_b_mps = Vec3::Zero();
  Vec3 dtheta_b_rad = Vec3::Zero();
};
ImuTruth imu_truth_of_step(const Scenario& sc, const Plant& plant, const PlantState& before,
                           const AttitudeObserver& att, double dt_s);

class RawSensors {
 public:
  /// The plant at ignition; draws the uplink from its true state.
  RawSensors(const Scenario& sc, const Plant& plant);
  /// Step 0 (t = 0): IMU zero (no interval yet), star tracker's first sample, range, velocimeter.
  RawMeasurements initial(const Plant& plant);
  /// After Plant::step(cmd, dt) that started from `before`.
  RawMeasurements step(const Plant& plant, const PlantState& before, double dt_s);
  const Uplink& uplink() const { return uplink_; }
  const AttitudeObserver& attitude() const { return att_; }
  const Imu& imu() const { return imu_; }

 private:
  RawMeasurements exteroceptive(const Plant& plant, RawMeasurements m);
  Scenario sc_;
  AttitudeObserver att_;
  Imu imu_;
  StarTracker star_;
  RangeSensor range_;
  Velocimeter vel_;
  Uplink uplink_;
};

}  // namespace sil
