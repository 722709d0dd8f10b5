// What a frame's cluster tells about the MAV: the search region the extractor looks in (the gate
// of a track, the grown region of a lost one), the measurement's covariance from the MAV's known
// size and the points' noise, the flat likelihood of a frame covering only part of the MAV, and
// the clutter test a weak cluster must pass.
#pragma once

#include <Eigen/Core>

#include "mavtrack/tracker/density_model.hpp"
#include "mavtrack/tracker/extraction.hpp"
#include "mavtrack/tracker/kalman_filter.hpp"
#include "mavtrack/tracker/sensor_noise.hpp"
#include "mavtrack/tracker/track_state.hpp"
#include "mavtrack/tracker/tracker_config.hpp"

namespace mavtrack {

class MeasurementModel {
 public:
  MeasurementModel(const TrackerConfig& config, const SensorNoise& noise, const DensityModel& density);

  /// Radius (m) of the region searched around `pred` for a frame of `integration_s`: the gate
  /// (capped) while tracking; coasting or lost, grown by the manoeuvre allowance and bounded by
  /// the MAV's top speed since the last fix.
  double gate_radius(const KalmanState& pred, double integration_s, const TrackState& track) const;
  /// The extractor's input for a track's frame of `duration` centred on `pred`'s time, with the
  /// MAV at `distance` flying at `speed` (for the count it may hold) seen from `origin`.
  ExtractionInput gate(const KalmanState& pred, double duration, double distance, double speed, int min_points,
                       const Eigen::Vector3d& origin, const TrackState& track) const;
  /// The lost search's input: around `center` (the prediction `pred` kept above the ground,
  /// whose height there is `ground`, if known).
  ReacquireInput search_region(const KalmanState& pred, const Eigen::Vector3d& center,
                               const std::optional<double>& ground, double integration_s, double distance,
                               int min_points, const Eigen::Vector3d& origin, const TrackState& track) const;

  /// The MAV's outline seen along `los` (line-of-sight frame, Extraction::los_basis) with the
  /// beam footprint (m).
  Eigen::Vector3d projected_extent(const Eigen::Vector3d& los, double distance) const;
  /// The measurement of the cluster `ex` at `distance` seen in a frame of `integration_s`
  /// (`pred`: the prediction at the frame's middle): centroid, covariance and, for a dense frame
  /// covering only part of the MAV across the line of sight, the flat span it bounds the centre to.
  Measurement measure(const Extraction& ex, double distance, double integration_s, int min_points,
                      const KalmanState& pred) const;
  Eigen::Matrix3d covariance(const Extraction& ex, double distance) const;

  /// Averages the rival MAV-sized clusters of a frame's gate of radius `gate` into the clutter
  /// density.
  void observe_clutter(int rivals, double gate, double integration_s);
  /// Whether a cluster below the stream's count, with innovation `in`, is likelier the MAV than
  /// clutter (always, without clutter).
  bool likelier_mav(const Innovation& in, double distance, double integration_s, double speed) const;
  double clutter_density() const { return clutter_density_; }

 private:
  const TrackerConfig* config_;
  SensorNoise noise_;
  const DensityModel* density_;
  double clutter_density_ = 0;  // rival MAV-sized clusters per m^3 and second in the gate (moving average)
};

}  // namespace mavtrack
