#include "mavtrack/eval/density_study.hpp"

#include <cmath>

#include "mavtrack/sim/simulator.hpp"
#include "mavtrack/tracker/density_model.hpp"
#include "mavtrack/tracker/tracker_config.hpp"

namespace mavtrack {

std::vector<DensitySample> measure_density(SensorModel model, const DensityStudyOptions& opt) {
  const SensorSpec& spec = sensor_spec(model);
  const Shape tello = make_tello_shape(opt.reflectivity);
  const Eigen::Vector3d half = 0.5 * tello.extents() + Eigen::Vector3d::Constant(3 * spec.range_noise);
  // The tracker's model with its Tello defaults (TrackerConfig: fill factor of the outline).
  const TrackerConfig defaults;
  const DensityModel density(spec, tello.extents(), opt.reflectivity, defaults.target.fill);
  // Azimuths across the field of view; elevation 0 (10 deg for the Mid-360, whose FoV starts at -7).
  const double span = spec.spinning ? 60.0 : 0.25 * spec.fov_h_deg;
  const double el = spec.spinning ? deg_to_rad(10.0) : 0.0;
  std::vector<DensitySample> out;
  for (double d : opt.distances) {
    Scenario sc;
    sc.seed = opt.seed;
    sc.duration = opt.duration_s;
    sc.sensor.model = model;
    std::vector<Eigen::Vector3d> centres;
    for (int k = -2; k <= 2; ++k) {
      const double az = deg_to_rad(span * k / 2.0);
      centres.emplace_back(d * std::cos(el) * std::cos(az), d * std::cos(el) * std::sin(az), d * std::sin(el));
    }
    for (std::size_t k = 0; k < centres.size(); ++k) {
      MovingObject o;
      o.shape = tello;
      o.fixed_yaw = 0.0;
      o.trajectory = Trajectory({0.0, opt.duration_s}, {centres[k], centres[k]},
                                {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
      if (k == 0)
        sc.target = o;
      else
        sc.distractors.push_back(o);
    }
    // Per target, the times of its returns.
    std::vector<std::vector<double>> hits(centres.size());
    Simulator sim(sc);
    PointChunk chunk;
    while (sim.next(chunk)) {
      for (const Point& p : chunk.points) {
        if (p.is_no_return()) continue;
        const Eigen::Vector3d q = p.xyz.cast<double>();
        for (std::size_t k = 0; k < centres.size(); ++k)
          if (((q - centres[k]).cwiseAbs().array() <= half.array()).all()) hits[k].push_back(ns_to_s(p.t));
      }
    }
    for (double I : opt.integration_s) {
      double sum = 0, sum2 = 0;
      int n = 0;
      const int windows = static_cast<int>(std::floor(opt.duration_s / I));
      for (std::size_t k = 0; k < centres.size(); ++k) {
        std::vector<int> counts(windows, 0);
        for (double t : hits[k]) {
          const int w = static_cast<int>(t / I);
          if (w < windows) ++counts[w];
        }
        for (int c : counts) {
          sum += c;
          sum2 += static_cast<double>(c) * c;
          ++n;
        }
      }
      DensitySample s;
      s.distance = d;
      s.integration_s = I;
      s.windows = n;
      s.mean = n > 0 ? sum / n : 0;
      s.stddev = n > 1 ? std::sqrt(std::max(0.0, (sum2 - n * s.mean * s.mean) / (n - 1))) : 0;
      s.model = density.expected_points(d, I, 0.0);
      out.push_back(s);
    }
  }
  return out;
}

double max_distance(const std::vector<DensitySample>& samples, double integration_s, double min_points) {
  double best = 0;
  for (const DensitySample& s : samples)
    if (std::abs(s.integration_s - integration_s) < 1e-9 && s.mean >= min_points) best = std::max(best, s.distance);
  return best;
}

}  // namespace mavtrack
