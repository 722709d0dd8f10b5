// Points on the MAV versus distance and integration time (the paper's density figure), measured
// in the simulator, next to the tracker's analytic density model.
#pragma once

#include <vector>

#include "mavtrack/core/sensor_spec.hpp"
#include "mavtrack/sim/scene.hpp"

namespace mavtrack {

struct DensitySample {
  double distance = 0, integration_s = 0;
  double mean = 0, stddev = 0;  ///< returns on the MAV per window
  double model = 0;             ///< the density model's prediction
  int windows = 0;
};

struct DensityStudyOptions {
  std::vector<double> distances;      ///< m
  std::vector<double> integration_s;  ///< s
  double duration_s = 2.0;            ///< simulated time per distance
  double reflectivity = 0.1;          ///< the Tello's dark plastic
  unsigned seed = 1;
};

/// Hovering Tellos at each distance, at five azimuths across the field of view (and 10 deg up for
/// the Mid-360): returns inside the MAV's box (grown by 3 sigma of range noise) per window.
std::vector<DensitySample> measure_density(SensorModel model, const DensityStudyOptions& options);

/// Largest distance whose mean count reaches `min_points` for integration time `integration_s`
/// (0 when none does).
double max_distance(const std::vector<DensitySample>& samples, double integration_s, double min_points);

}  // namespace mavtrack
