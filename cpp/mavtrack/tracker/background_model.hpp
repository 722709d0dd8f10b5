// Online static-scene model: for every direction from the sensor (a cell of a world azimuth x
// elevation grid), the farthest surface recently seen through it. Anything in front of that
// surface is foreground (the MAV, a person, mixed returns between the MAV and a wall); a return
// at the surface is the wall, column or floor behind and is not searched for the MAV.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdlib>
#include <memory>

#include "mavtrack/core/point.hpp"

namespace mavtrack {

struct BackgroundConfig {
  bool enabled = true;
  double cell_deg = 0.25;     ///< grid resolution: about a third of a Tello at 8 m
  double min_el_deg = -60.0;  ///< elevation range covered (world frame, from the sensor)
  double max_el_deg = 60.0;
  /// Learned around the search region out to this far (m): a coasting search region grows by
  /// 0.5 max_accel t^2, 2.5 m in the first min_static_s, and a wall it reaches must be known.
  double learn_margin = 2.5;
  double exclusion = 0.1;  ///< not learned within the MAV's half diagonal plus this of the track (m)
  double forget_s = 5.0;   ///< a surface not seen again for this long gives way to a nearer one
  /// A surface is background once returns have reached it over this long: a MAV passing through a
  /// cell leaves it within a fraction of a second, a wall stays.
  double min_static_s = 1.0;
  double range_tolerance = 0.08;  ///< returns this close to the surface are background (m), plus noise
  /// Pulse length of the sensor (m; Livox: ~0.45): echoes nearer each other than this merge, so a
  /// return this close in front of a learned surface may be a mix of the MAV and the surface.
  double mixed_depth = 0.45;
  /// Moves a possibly mixed return (with a surface other than the ground behind it) to the middle
  /// of the depths the MAV can have: between that surface minus mixed_depth and the return.
  bool mixed_correction = true;
  friend bool operator==(const BackgroundConfig&, const BackgroundConfig&) = default;
};

class BackgroundModel {
 public:
  explicit BackgroundModel(const BackgroundConfig& config);

  /// Learns one return at `rel` (world axes, relative to the sensor origin) measured at `t`.
  void learn(const Eigen::Vector3f& rel, TimeNs t);
  /// True when `rel` lies at the learned surface of its direction, within range_tolerance +
  /// `noise` (m).
  bool is_background(const Eigen::Vector3f& rel, float noise) const;
  /// How far in front of a learned surface `rel` lies, when by less than mixed_depth; else 0.
  float gap_to_surface(const Eigen::Vector3f& rel) const;
  void clear();
  /// The same surfaces learned (at the same times) in every cell.
  friend bool operator==(const BackgroundModel& a, const BackgroundModel& b) {
    return a.t0_ == b.t0_ && a.n_cells_ == b.n_cells_ &&
           std::equal(a.cells_.get(), a.cells_.get() + a.n_cells_, b.cells_.get());
  }

 private:
  // One static surface seen through a cell (times in seconds since the first learned return).
  struct Surface {
    float range = 0;  // m; 0 = free
    float first = 0;  // first time a return reached it
    float seen = 0;   // last time a return reached it
    friend bool operator==(const Surface&, const Surface&) = default;
  };
  // Two surfaces per cell: at the edge of a column a cell sees both the column and the wall
  // behind it, and both are background.
  struct Cell {
    Surface s[2];
    friend bool operator==(const Cell&, const Cell&) = default;
  };
  // Index of the cell of `rel` and its range; false outside the grid.
  bool locate(const Eigen::Vector3f& rel, std::size_t& index, float& range) const;

  BackgroundConfig config_;
  int cols_ = 0, rows_ = 0;
  float inv_cell_ = 0, min_el_ = 0;
  float forget_ = 0, min_static_ = 0;
  TimeNs t0_ = -1;
  // Zeroed by calloc, so that the system hands out zero pages on first touch: the grid covers
  // every world azimuth (the robot may turn), but only the directions the sensor has seen cost
  // memory and time.
  struct Free {
    void operator()(Cell* c) const { std::free(c); }
  };
  std::unique_ptr<Cell[], Free> cells_;
  std::size_t n_cells_ = 0;
  void allocate();
};

}  // namespace mavtrack
