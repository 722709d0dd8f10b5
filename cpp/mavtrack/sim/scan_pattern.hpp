// Scan patterns: the beam direction of every point of a Livox sensor as a function of its
// index (time), from a physically motivated model of the sensor's optics.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "mavtrack/core/point.hpp"
#include "mavtrack/core/sensor_spec.hpp"

namespace mavtrack {

/// Scan pattern of one sensor: the beam direction of every point. `seed` sets the prism phases
/// at power-on, so two seeds give different, statistically equal patterns.
///
/// The beam deflection is a sum of rotating optical elements (Risley-prism style): element r
/// turns at a constant rate, and each of its harmonics h adds
///   u += au cos(h theta_r + pu),  v += av cos(h theta_r + pv)
/// to the horizontal (u) and vertical (v) deflection. Incommensurate rates make the pattern
/// non-repetitive. Every laser adds a fixed (u, v) offset; lasers fire round-robin. The Mid-360
/// has its own model (a spinning head sweeping a short line of lasers up and down), and any model
/// can be driven by a Livox scan table instead. Parameters per model: docs/SIMULATOR.md.
class ScanPattern {
 public:
  /// One harmonic of one rotating element (angles in degrees in the tables, radians here).
  struct Term {
    int rotor = 0;
    int harmonic = 1;
    double au = 0, pu = 0, av = 0, pv = 0;
  };
  /// How the deflection (u, v) becomes a direction.
  enum class Mapping {
    az_el,       ///< u = azimuth, v = elevation (elongated patterns: Horizon)
    deflection,  ///< (u, v) = deflection vector off the x axis (prism rosettes: Mid-40/70, Avia, Tele-15)
    spinning,    ///< a spinning head sweeping a short line of lasers up and down (Mid-360)
    table,       ///< directions read from a scan table, in firing order, wrapping at its end
  };
  /// Unit beam directions in firing order (a Livox scan table, io/scan_table.hpp).
  using Table = std::vector<Eigen::Vector3d>;

  ScanPattern(SensorModel model, std::uint64_t seed);
  /// The pattern of a scan table: point i fires at i / point_rate of `model` along
  /// table[i mod size] (unit vectors); laser i mod lasers. Throws std::invalid_argument when the
  /// table is empty.
  ScanPattern(SensorModel model, std::shared_ptr<const Table> table);

  const SensorSpec& spec() const { return *spec_; }
  /// Unit beam direction (sensor frame: x forward, y left, z up) of point `index`, fired at
  /// time index * point_interval.
  Eigen::Vector3d direction(std::int64_t index) const;
  /// Laser line of point `index`.
  int line(std::int64_t index) const { return static_cast<int>(index % spec_->lasers); }
  /// Time of point `index` since the start of scanning.
  TimeNs time(std::int64_t index) const;
  /// Index of the first point fired at or after `t`.
  std::int64_t first_index_at(TimeNs t) const;

  /// How far (degrees) beam centres may reach beyond the data-sheet FoV edge: the real Horizon
  /// overshoots its quoted 25.1 deg vertically, and the laser stack of the circular models
  /// pokes slightly out of the quoted ellipse at its left and right ends.
  double overscan_deg() const { return overscan_deg_; }

 private:
  struct FastTerm {
    int rotor, harmonic;
    double uc, us, vc, vs;  // amplitude * cos/sin of the phase, radians
  };

  Eigen::Vector3d spin_sweep(std::int64_t index) const;

  const SensorSpec* spec_;
  Mapping mapping_ = Mapping::az_el;
  std::shared_ptr<const Table> table_;
  std::vector<double> rotor_hz_;
  static constexpr std::size_t kMaxRotors = 4;
  std::vector<double> turns_per_point_;  // rotor turns per point
  std::vector<double> phase_;            // power-on phases, radians
  std::vector<double> phase_turns_;      // the same in turns
  std::vector<FastTerm> terms_;
  double u0_ = 0, v0_ = 0;                     // pattern centre, radians
  std::vector<Eigen::Vector2d> laser_offset_;  // per-laser (u, v) offsets, radians
  double overscan_deg_ = 0;
};

/// Fraction of the field of view covered by the points fired in [0, duration): the FoV is cut
/// into cells of `cell_deg` x `cell_deg` on the sphere (rows of `cell_deg` in elevation, each
/// row cut into azimuth cells `cell_deg / cos(elevation)` wide, so that all cells have about the
/// same solid angle); cells whose centre is in the FoV count, and a cell is covered once a beam
/// centre falls into it.
double fov_coverage(const ScanPattern& pattern, double duration_s, double cell_deg = 0.28);
/// fov_coverage at each of `durations_s`, from one pass over the points.
std::vector<double> fov_coverage_curve(const ScanPattern& pattern, std::vector<double> durations_s,
                                       double cell_deg = 0.28);

}  // namespace mavtrack
