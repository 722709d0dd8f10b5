// Per-frame extraction of the MAV from the gated points of one stream's window: motion-
// compensated gate around the prediction, the cluster nearest the prediction, robust centroid and
// visible-surface bias correction. Also the local ground model used to remove ground points.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "mavtrack/core/point.hpp"
#include "mavtrack/tracker/density_model.hpp"
#include "mavtrack/tracker/types.hpp"

namespace mavtrack {

struct ExtractionConfig {
  double gate_sigma = 3.0;       ///< gate radius: this many position sigmas ...
  double gate_margin = 0.05;     ///< ... plus the MAV's half diagonal, half the blur and this (m)
  double gate_max_radius = 1.0;  ///< cap of the gate while tracking (m)
  /// Fewest points a frame is accepted with. Any MAV-sized cluster (nothing but noise in the shell
  /// out to twice the cluster radius) counts: the sensor may deliver fewer returns than the density
  /// model expects (a dark MAV, a sparse part of the pattern). A cluster below min(stream
  /// min_points, half the expected count) must also pass the innovation test (nis_gate). One point
  /// suffices: its covariance spans the whole MAV.
  int min_cluster_points = 1;
  /// Innovations whose normalised squared distance exceeds this are rejected (chi-square, 3 dof,
  /// 99.9 %); while lost, a cluster beyond it restarts the filter instead.
  double nis_gate = 16.27;
  bool motion_compensation = true;      ///< move points to the frame's mean time with the velocity
  bool surface_bias_correction = true;  ///< shift the centroid by the hidden half depth of the MAV
  /// Points closer than this to the ground (in units of the ground points' z noise, at least 1 cm)
  /// are removed.
  double ground_margin_sigma = 3.0;
  friend bool operator==(const ExtractionConfig&, const ExtractionConfig&) = default;
};

/// What one frame's extraction needs to know about the track.
struct ExtractionInput {
  Eigen::Vector3d p_pred = Eigen::Vector3d::Zero();  ///< predicted position at t_ref (world)
  Eigen::Vector3d v = Eigen::Vector3d::Zero();       ///< velocity estimate (world)
  TimeNs t_ref = 0;
  double gate_radius = 0.3;                                 ///< m
  Eigen::Vector3d sensor_origin = Eigen::Vector3d::Zero();  ///< world
  double point_sigma = 0.02;                                ///< 1-sigma noise of one point (m)
  /// Whether a cluster of ground-noise returns only (WorldPoint::ground_noise) may be the MAV:
  /// the tracker allows it for a track predicted on the ground.
  bool accept_ground_noise = false;
  /// Largest extent of the MAV's points across the line of sight (horizontally, upwards; m): a
  /// cluster wider than this is something else (a larger drone, a person) near the MAV.
  Eigen::Vector2d max_extent = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  /// Most returns a cluster of the MAV may hold: a part of a larger object (a person, a crate the
  /// background model has partly learned) can be MAV-sized, but holds far more returns than the
  /// MAV gives at its range.
  int max_points = std::numeric_limits<int>::max();
};

struct Extraction {
  bool found = false;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< world, at t_mean
  TimeNs t_mean = 0;                                   ///< mean time of the cluster's points
  int points = 0;                                      ///< cluster size
  int gated = 0;                                       ///< points inside the gate
  Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();    ///< sample covariance of the cluster (m^2)
  double surface_offset = 0;                           ///< bias correction applied (m)
  /// Columns: the line of sight and two directions across it (horizontal, then up-ish), world.
  Eigen::Matrix3d los_basis = Eigen::Matrix3d::Identity();
  /// Extent of the cluster's points along each column of los_basis (max - min, m).
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();
  int mixed = 0;       ///< cluster points that may be mixed returns with a surface behind (WorldPoint::mixed)
  int candidates = 0;  ///< MAV-sized clusters considered (reacquisition only)
  int oversized = 0;   ///< clusters passed over because they continue beyond the MAV's size
  /// Other MAV-sized clusters in the gate besides the one found (extract only): the clutter a
  /// weak cluster competes with.
  int rivals = 0;
};

/// A search for the MAV without a trusted prediction (the track is lost).
struct ReacquireInput {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();   ///< predicted position (world)
  double radius = 1.0;                                ///< search radius (m)
  Eigen::Matrix3d cov = Eigen::Matrix3d::Identity();  ///< predicted position covariance (m^2)
  Eigen::Vector3d sensor_origin = Eigen::Vector3d::Zero();
  double point_sigma = 0.02;
  /// A candidate needs max(min_points, a quarter of the count `density` expects at its own range
  /// over integration_s): a MAV 1 m from the sensor returns hundreds of points, so two points
  /// there are clutter. It may hold at most the acquisition's max_count_ratio x the larger of
  /// that count and stream_min_points: more is a larger object.
  int min_points = 2;
  int stream_min_points = 4;
  const DensityModel* density = nullptr;
  double integration_s = 0.05;
  double max_mahalanobis = 16.27;  ///< squared, against cov + the MAV's own spread
  /// Lowest centroid height of a candidate (world z): a MAV resting on the ground has its
  /// returns' centroid above half its height, the ground's leftover noise returns do not.
  double min_z = -std::numeric_limits<double>::infinity();
  bool accept_ground_noise = false;  ///< as in ExtractionInput
  /// Size across the line of sight: a candidate's points over the whole frame (integration_s)
  /// and within any `slice_s` of it may span at most the MAV's outline seen from the sensor
  /// (projected_extent with `footprint_rad`) plus `noise_rad` x its range and `max_speed` x that
  /// duration (the smear of a MAV of unknown velocity). A larger static object the background model has not learned yet
  /// (a crate, a column's foot) is MAV-sized by the neighbourhood test when the cluster radius holds all of it.
  double footprint_rad = 0.0;
  double noise_rad = std::numeric_limits<double>::infinity();
  double max_speed = 0.0;
  double slice_s = 0.01;
};

/// Size test of a cluster of `inside` points within the cluster radius rc: true when at most
/// max(1, inside / 2) more points lie within 2 rc of its centre.
bool is_mav_sized(int inside, int within_twice);

/// Outline (m) of a MAV of full size `size` seen along `los` (unit, world) at `distance`, in the
/// line-of-sight frame (Extraction::los_basis: depth, across horizontally, across upwards): its
/// widest horizontal outline over the unknown yaw, plus the beam footprint `footprint_rad`.
Eigen::Vector3d projected_extent(const Eigen::Vector3d& size, const Eigen::Vector3d& los, double distance,
                                 double footprint_rad);

/// Offset (m) of the centroid of the visible surface of a box of full size `size` from its
/// centre, along the line of sight `los` (unit, world), averaged over the box's unknown yaw.
double visible_surface_offset(const Eigen::Vector3d& size, const Eigen::Vector3d& los);

class Extractor {
 public:
  /// `target_size`: the MAV's full extents; `max_count_ratio`: AcquisitionConfig's.
  Extractor(const ExtractionConfig& config, const Eigen::Vector3d& target_size, double max_count_ratio);

  /// Extracts the MAV from `points` (time-ordered, ground already removed): the MAV-sized cluster
  /// (is_mav_sized) seeded nearest the prediction; clusters that continue beyond the MAV are
  /// passed over. Reuses internal buffers: no allocation once they have grown to the largest frame.
  const Extraction& extract(std::span<const WorldPoint> points, const ExtractionInput& in);
  /// Finds the MAV among every cluster of the search region: clusters no bigger than the MAV
  /// (points that continue beyond twice its radius belong to a wall or a person) with at least
  /// min_points, the one with the smallest Mahalanobis distance from the prediction wins.
  const Extraction& reacquire(std::span<const WorldPoint> points, const ReacquireInput& in);

 private:
  struct Gated {
    Eigen::Vector3d p;  // motion-compensated (when enabled) relative to the prediction's path
    TimeNs t;
    bool background = false;
    bool mixed = false;
    bool ground_noise = false;
  };
  // Fills gated_ (within the gate around the predicted path) and shell_ (out to `reach`).
  void collect_gate(std::span<const WorldPoint> points, const ExtractionInput& in, double reach);
  // The cluster nearest the prediction that passes the size tests; the others counted.
  void select_nearest(const ExtractionInput& in, double rc2);
  // Marks the gated points within sqrt(rc2) of c as assigned; returns those within sqrt(outer2).
  int claim(const Eigen::Vector3d& c, double rc2, double outer2);
  // The lost search's tests of a cluster of n points at c: count for its range, size, height.
  bool is_candidate(const ReacquireInput& in, const Eigen::Vector3d& c, int n, bool mav_sized, double rc2);
  // Points of the size test's shell around a cluster at `c`: every foreground point, and the
  // background points within depth_tol of the cluster's depth along `los` (a leftover return of
  // a column has the column around it; a MAV in front of a wall does not continue into the wall
  // behind it). A negative depth_tol counts no background point.
  int shell_count(const Eigen::Vector3d& c, const Eigen::Vector3d& los, double outer2, double depth_tol) const;
  // Mean shift from `c` over the gated points with window radius sqrt(rc2); returns the count.
  int mean_shift(Eigen::Vector3d& c, double rc2) const;
  // True when every gated point within sqrt(rc2) of `c` is a ground-noise return.
  bool only_ground_noise(const Eigen::Vector3d& c, double rc2) const;
  /// Index of the unassigned gated point nearest the prediction (gated_.size() when none), marked
  /// assigned: candidates come in order of distance (the paper's nearest neighbour first).
  std::size_t take_nearest_unassigned();
  // Spans across the line of sight (horizontally, upwards) of the gated points within sqrt(rc2)
  // of `c` (relative to `base`): over all of them, and the largest inside any slice_s of time.
  void spans_across(const Eigen::Vector3d& c, double rc2, const Eigen::Vector3d& base,
                    const Eigen::Vector3d& sensor_origin, double slice_s, Eigen::Vector2d& whole,
                    Eigen::Vector2d& sliced) const;
  // Fills result_ from the gated points within sqrt(rc2) of c (relative to `origin_rel`).
  void finalize(const Eigen::Vector3d& c, double rc2, const Eigen::Vector3d& base, const Eigen::Vector3d& v,
                TimeNs t_ref, bool compensated, const Eigen::Vector3d& sensor_origin, double point_sigma);

  const ExtractionConfig* config_;
  Eigen::Vector3d size_;
  double max_count_ratio_;
  // Mean-shift window: the target's full diagonal. The window sits on the centroid of the visible
  // side, not on the centre; a half diagonal would clip the far ends of an obliquely seen side
  // face and pull a large MAV's centroid sideways.
  double cluster_radius_;
  std::vector<Gated> gated_;
  std::vector<Gated> shell_;  // points outside the gate but near enough for the size test
  std::vector<char> assigned_;
  Extraction result_;
};

/// Local ground height from points in an annulus around the MAV's prediction: the lowest dense
/// layer of their heights. Works with the MAV on the ground (the annulus excludes the MAV) and
/// next to walls (walls only add points above the ground layer).
class GroundModel {
 public:
  explicit GroundModel(std::size_t capacity = 2048);

  void add(TimeNs t, float z) {
    ring_[head_] = {t, z};
    head_ = (head_ + 1) % ring_.size();
    if (size_ < ring_.size()) ++size_;
  }
  /// Re-estimates from the samples newer than t - window_s; `noise_sigma` is the ground points'
  /// height noise. Keeps the previous estimate when too few samples are recent.
  std::optional<double> update(TimeNs t, double window_s, double noise_sigma);
  std::optional<double> height() const { return height_; }
  void clear() {
    size_ = 0;
    height_.reset();
  }

 private:
  struct Sample {
    TimeNs t;
    float z;
  };
  std::vector<Sample> ring_;
  std::size_t head_ = 0, size_ = 0;
  std::vector<float> scratch_;
  std::optional<double> height_;
};

}  // namespace mavtrack
