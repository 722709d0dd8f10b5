// The original implementation's per-frame pipeline as the baseline of the benchmarks: for every
// integrated frame, filter the whole frame (no-returns and blind zone, ground), build a search
// tree over everything left, find the points within a radius of the predicted position and take
// their centroid as the MAV's position. Two implementations of the same algorithm: PCL (PassThrough, KdTreeFLANN,
// radiusSearch, compute3DCentroid), as the original did, and one plain pass over the frame.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <span>
#include <vector>

#include "mavtrack/core/point.hpp"
#include "mavtrack/core/pose.hpp"
#include "mavtrack/eval/metrics.hpp"
#include "mavtrack/tracker/tracker_config.hpp"

namespace mavtrack::bench {

/// One integrated frame: the points with from <= t < to.
struct Frame {
  TimeNs from = 0, to = 0;
  StreamId stream = StreamId::hf;
};

struct BaselineConfig {
  SensorPose sensor_pose;
  double ground_z = 0;
  Eigen::Vector3d target_size{0.098, 0.0925, 0.041};
  double min_range = 0.1;      ///< sensor x below this is a no-return or the blind zone
  double ground_margin = 0.1;  ///< lowest kept height above the ground (m)
  double radius_margin = 0.05;
};

/// What one frame's pipeline computes.
struct FrameResult {
  bool found = false;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  int neighbours = 0;  ///< points within the radius
  int filtered = 0;    ///< points left by the filters
};

/// The per-frame pipeline, given the frame's raw points (sensor frame) and the search.
class Pipeline {
 public:
  virtual ~Pipeline() = default;
  virtual FrameResult extract(std::span<const Point> frame, const Eigen::Vector3d& centre, double radius, double z_lo,
                              double z_hi) = 0;
};

/// The same algorithm in one pass over the frame, without a tree.
std::unique_ptr<Pipeline> make_one_pass_pipeline(const BaselineConfig& config);
/// The PCL pipeline; null when the benchmarks were built without PCL.
std::unique_ptr<Pipeline> make_pcl_pipeline(const BaselineConfig& config);

struct BaselineFrame {
  Frame frame;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0, z_lo = 0, z_hi = 0;
  FrameResult result;
  std::size_t frame_points = 0;  ///< points of the frame (before the filters)
  double cpu_s = 0, wall_s = 0;  ///< thread CPU and wall time of the pipeline on this frame
};

struct BaselineRun {
  std::vector<BaselineFrame> frames;
  std::vector<TrackSample> track;  ///< one estimate per frame, at its end
  double cpu_s = 0;                ///< thread CPU time of the whole run
};

/// Runs `pipe` over `frames` (ordered by end time) of the time-ordered `points`, predicting each
/// frame's search centre from the last fixes (constant velocity), as the original tracker did.
BaselineRun run_baseline(std::span<const Point> points, std::span<const Frame> frames, const BaselineConfig& config,
                         TimeNs t0, const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, Pipeline& pipe);

/// Largest centroid difference (m) when `pipe` reruns the frames of `run` with the same searches,
/// and the number of frames whose found flag or neighbour count differs.
struct Agreement {
  double max_diff_m = 0;
  int compared = 0, mismatched = 0;
};
Agreement compare(std::span<const Point> points, const BaselineRun& run, Pipeline& pipe);

/// Thread CPU time (s).
double thread_cpu_s();

}  // namespace mavtrack::bench
