// The raw sensor suite following the plant (sil/raw_sensors.hpp).
#include "sil/raw_sensors.hpp"

namespace sil {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// The plant's true thrust direction for the axis (the scenario's misalignment), MCI: the same
/// call Plant::step makes (misaligned_thrust_direction with the site east and the azimuth).
Vec3 true_thrust_direction(const Scenario& sc, const Plant& plant, const Vec3& axis) {
  const double err_deg = sc.dispersion.thrust_dir_error_deg;
  if (err_deg == 0.0) return axis;
  return misaligned_thrust_direction(axis, plant.terrain().frame().east, err_deg * kDeg, misalignment_azimuth_rad(sc));
}

}  // namespace

ImuTruth imu_truth_of_step(const Scenario& sc, const Plant& plant, const PlantState& before,
                           const AttitudeObserver& att, double dt_s) {
  const PlantState& after = plant.state();
  Vec3 dv_mci;
  if (plant.touchdown().happened) {  // this step ended on the ground: impact and support
    dv_mci = kinematic_delta_v(before.v_mci_mps, after.v_mci_mps, after.r_mci_m, sc.moon.gm_m3ps2, dt_s);
  } else {
    dv_mci = burn_delta_v(after.thrust_N, before.mass_kg, after.mass_kg,
                          true_thrust_direction(sc, plant, after.axis_mci), dt_s);
  }
  ImuTruth t;
  t.dv_b_mps = att.q_mci_b().conjugate() * dv_mci;
  t.dtheta_b_rad = att.dtheta_b_rad();
  return t;
}

RawSensors::RawSensors(const Scenario& sc, const Plant& plant)
    : sc_(sc),
      att_(plant.state().axis_mci, plant.state().r_mci_m),
      imu_(sc.imu),
      star_(sc.star_tracker),
      range_(sc.range_sensor, sc.moon.rotation_rate_radps),
      vel_(sc.velocimeter, sc.moon.rotation_rate_radps),
      uplink_(draw_uplink(sc.uplink, plant.state().t_s, plant.state().r_mci_m, plant.state().v_mci_mps)) {}

RawMeasurements RawSensors::exteroceptive(const Plant& plant, RawMeasurements m) {
  const PlantState& x = plant.state();
  m.star = star_.measure(x.t_s, att_.q_mci_b());
  m.range = range_.measure(x.t_s, x.r_mci_m, att_.q_mci_b(), plant.terrain());
  m.vel = vel_.measure(x.t_s, x.r_mci_m, x.v_mci_mps, att_.q_mci_b(), plant.terrain());
  return m;
}

RawMeasurements RawSensors::initial(const Plant& plant) {
  RawMeasurements m;
  m.imu.t_s = plant.state().t_s;  // zero increments, valid (docs/sensors.md: at step 0 both are zero)
  return exteroceptive(plant, m);
}

RawMeasurements RawSensors::step(const Plant& plant, const PlantState& before, double dt_s) {
  att_.step(before.axis_mci, plant.state().axis_mci, dt_s);
  const ImuTruth truth = imu_truth_of_step(sc_, plant, before, att_, dt_s);
  RawMeasurements m;
  m.imu = imu_.measure(plant.state().t_s, truth.dv_b_mps, truth.dtheta_b_rad, dt_s);
  return exteroceptive(plant, m);
}

}  // namespace sil
