// Static scene and moving objects, with exact ray casting.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace mavtrack {

/// Oriented box (yaw about z only, as walls, columns and furniture stand).
struct Box {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d size = Eigen::Vector3d::Ones();  ///< full extents, metres
  double yaw = 0;                                  ///< radians
  double reflectivity = 0.5;                       ///< Lambertian, 0..1
};

/// Vertical cylinder (propeller guards, a person's body).
struct Cylinder {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< centre of the axis segment
  double radius = 0.1;
  double height = 0.1;
  double reflectivity = 0.5;
};

/// A ray hit: distance along the unit ray, cosine of the incidence angle and reflectivity.
struct Hit {
  double range = 0;
  double cos_incidence = 1;
  double reflectivity = 0;
};

std::optional<Hit> intersect(const Box& box, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir);
std::optional<Hit> intersect(const Cylinder& c, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir);

/// A rigid shape made of boxes and cylinders in its own body frame (x forward, z up, origin at
/// the geometric centre).
struct Shape {
  std::vector<Box> boxes;
  std::vector<Cylinder> cylinders;

  /// Radius of a sphere around the origin enclosing the shape.
  double bounding_radius() const;
  /// Axis-aligned extents of the shape in its body frame (full sizes).
  Eigen::Vector3d extents() const;
  /// Nearest hit of a ray given in the body frame.
  std::optional<Hit> intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const;
};

/// DJI/Ryze Tello: 98 x 92.5 x 41 mm, a central body with four propeller guards.
Shape make_tello_shape(double reflectivity);
/// A box-shaped target of the given full size.
Shape make_box_shape(const Eigen::Vector3d& size, double reflectivity);
/// A walking person of the given height (torso, head and legs), for distractor tests.
Shape make_person_shape(double height, double reflectivity);

/// Static world: optional ground plane and boxes. Ray casting is exact.
struct Scene {
  std::optional<double> ground_z;  ///< height of the ground plane; none = no ground
  double ground_reflectivity = 0.2;
  std::vector<Box> boxes;

  /// Nearest hit of a world-frame ray, or none.
  std::optional<Hit> intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range) const;
};

}  // namespace mavtrack
