#include "mavtrack/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mavtrack {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = 1e-9;

}  // namespace

std::optional<Hit> intersect(const Box& box, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) {
  // Slab test in the box frame.
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  const Eigen::Vector3d d0 = origin - box.center;
  const Eigen::Vector3d o(c * d0.x() + s * d0.y(), -s * d0.x() + c * d0.y(), d0.z());
  const Eigen::Vector3d d(c * dir.x() + s * dir.y(), -s * dir.x() + c * dir.y(), dir.z());
  const Eigen::Vector3d half = 0.5 * box.size;
  double t_near = -kInf, t_far = kInf;
  int axis_near = 0;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < kEps) {
      if (std::abs(o[a]) > half[a]) return std::nullopt;
      continue;
    }
    double t1 = (-half[a] - o[a]) / d[a];
    double t2 = (half[a] - o[a]) / d[a];
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > t_near) {
      t_near = t1;
      axis_near = a;
    }
    t_far = std::min(t_far, t2);
    if (t_near > t_far) return std::nullopt;
  }
  if (t_near <= kEps) return std::nullopt;  // origin inside or box behind: no visible face
  return Hit{t_near, std::abs(d[axis_near]), box.reflectivity};
}

std::optional<Hit> intersect(const Cylinder& cyl, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) {
  const Eigen::Vector3d o = origin - cyl.center;
  const double h = 0.5 * cyl.height;
  double best = kInf, best_cos = 1;
  // Side surface: |o_xy + t d_xy| = r.
  const double a = dir.x() * dir.x() + dir.y() * dir.y();
  if (a > kEps) {
    const double b = o.x() * dir.x() + o.y() * dir.y();
    const double cc = o.x() * o.x() + o.y() * o.y() - cyl.radius * cyl.radius;
    const double disc = b * b - a * cc;
    if (disc >= 0) {
      const double t = (-b - std::sqrt(disc)) / a;
      if (t > kEps && std::abs(o.z() + t * dir.z()) <= h) {
        const Eigen::Vector2d n = (o.head<2>() + t * dir.head<2>()) / cyl.radius;
        best = t;
        best_cos = std::abs(n.x() * dir.x() + n.y() * dir.y());
      }
    }
  }
  // Caps.
  if (std::abs(dir.z()) > kEps) {
    for (double zc : {-h, h}) {
      const double t = (zc - o.z()) / dir.z();
      if (t > kEps && t < best) {
        const Eigen::Vector2d p = o.head<2>() + t * dir.head<2>();
        if (p.squaredNorm() <= cyl.radius * cyl.radius) {
          best = t;
          best_cos = std::abs(dir.z());
        }
      }
    }
  }
  if (best == kInf) return std::nullopt;
  return Hit{best, best_cos, cyl.reflectivity};
}

double Shape::bounding_radius() const {
  double r = 0;
  for (const Box& b : boxes) r = std::max(r, b.center.norm() + 0.5 * b.size.norm());
  for (const Cylinder& c : cylinders) r = std::max(r, c.center.norm() + std::hypot(c.radius, 0.5 * c.height));
  return r;
}

Eigen::Vector3d Shape::extents() const {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = Eigen::Vector3d::Constant(-kInf);
  for (const Box& b : boxes) {
    const double c = std::abs(std::cos(b.yaw)), s = std::abs(std::sin(b.yaw));
    const Eigen::Vector3d half(0.5 * (c * b.size.x() + s * b.size.y()), 0.5 * (s * b.size.x() + c * b.size.y()),
                               0.5 * b.size.z());
    lo = lo.cwiseMin(b.center - half);
    hi = hi.cwiseMax(b.center + half);
  }
  for (const Cylinder& cy : cylinders) {
    const Eigen::Vector3d half(cy.radius, cy.radius, 0.5 * cy.height);
    lo = lo.cwiseMin(cy.center - half);
    hi = hi.cwiseMax(cy.center + half);
  }
  return (boxes.empty() && cylinders.empty()) ? Eigen::Vector3d::Zero() : Eigen::Vector3d(hi - lo);
}

std::optional<Hit> Shape::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const {
  std::optional<Hit> best;
  auto take = [&](const std::optional<Hit>& h) {
    if (h && (!best || h->range < best->range)) best = h;
  };
  for (const Box& b : boxes) take(mavtrack::intersect(b, origin, dir));
  for (const Cylinder& c : cylinders) take(mavtrack::intersect(c, origin, dir));
  return best;
}

Shape make_tello_shape(double reflectivity) {
  // Overall 98 x 92.5 x 41 mm: a 54 x 42 x 41 mm body and four 44 mm guard rings (modelled as
  // 12 mm tall discs) whose outer edges give the overall footprint.
  Shape s;
  s.boxes.push_back(Box{Eigen::Vector3d::Zero(), Eigen::Vector3d(0.054, 0.042, 0.041), 0.0, reflectivity});
  const double r = 0.022, gx = 0.049 - r, gy = 0.04625 - r;
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0})
      s.cylinders.push_back(Cylinder{Eigen::Vector3d(sx * gx, sy * gy, 0.0105), r, 0.012, reflectivity});
  return s;
}

Shape make_box_shape(const Eigen::Vector3d& size, double reflectivity) {
  Shape s;
  s.boxes.push_back(Box{Eigen::Vector3d::Zero(), size, 0.0, reflectivity});
  return s;
}

Shape make_person_shape(double height, double reflectivity) {
  // Proportions of an adult: legs 48 %, torso 36 %, head and neck 16 % of the height (origin at
  // the geometric centre, so the feet are at -height/2).
  Shape s;
  const double z0 = -0.5 * height;
  const double leg = 0.48 * height, torso = 0.36 * height, head = 0.16 * height;
  for (double y : {-0.1, 0.1})
    s.cylinders.push_back(Cylinder{Eigen::Vector3d(0, y, z0 + 0.5 * leg), 0.07, leg, reflectivity});
  s.boxes.push_back(
      Box{Eigen::Vector3d(0, 0, z0 + leg + 0.5 * torso), Eigen::Vector3d(0.25, 0.42, torso), 0.0, reflectivity});
  s.cylinders.push_back(Cylinder{Eigen::Vector3d(0, 0, z0 + leg + torso + 0.5 * head), 0.09, head, reflectivity});
  return s;
}

std::optional<Hit> Scene::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range) const {
  std::optional<Hit> best;
  if (ground_z && std::abs(dir.z()) > kEps) {
    const double t = (*ground_z - origin.z()) / dir.z();
    if (t > kEps && t < max_range) best = Hit{t, std::abs(dir.z()), ground_reflectivity};
  }
  for (const Box& b : boxes) {
    auto h = mavtrack::intersect(b, origin, dir);
    if (h && h->range < max_range && (!best || h->range < best->range)) best = h;
  }
  return best;
}

}  // namespace mavtrack
