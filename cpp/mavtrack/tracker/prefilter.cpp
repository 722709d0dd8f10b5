#include "mavtrack/tracker/prefilter.hpp"

#include <cmath>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#include <xmmintrin.h>
#endif

namespace mavtrack {
namespace {
// Far from the search region the background model learns from one return in this many.
constexpr unsigned kBackgroundStride = 32;
// Returns the region test takes together (see Prefilter::insert).
constexpr std::size_t kBlock = 8;
static_assert(kBackgroundStride > kBlock);

// Whether any of the m <= kBlock returns at `b` lies within sqrt(r2) of `c` (sensor frame). NaN
// coordinates are never within.
bool any_within(const Point* b, std::size_t m, const Eigen::Vector3f& c, float r2) {
#if defined(__SSE2__)
  if (m == kBlock) {
    // xyz is Point's first member and padding follows it: 16 bytes from it lie inside the Point.
    static_assert(sizeof(Point) >= 16 && kBlock % 4 == 0);
    const __m128 cx = _mm_set1_ps(c.x()), cy = _mm_set1_ps(c.y()), cz = _mm_set1_ps(c.z()), rr = _mm_set1_ps(r2);
    __m128 hit = _mm_setzero_ps();
    for (std::size_t k = 0; k < kBlock; k += 4) {
      // One unaligned load per return (x, y, z and the padding), transposed so that each
      // register holds one coordinate of four returns; the padding lane is dropped.
      __m128 x = _mm_loadu_ps(b[k].xyz.data()), y = _mm_loadu_ps(b[k + 1].xyz.data());
      __m128 z = _mm_loadu_ps(b[k + 2].xyz.data()), w = _mm_loadu_ps(b[k + 3].xyz.data());
      _MM_TRANSPOSE4_PS(x, y, z, w);
      x = _mm_sub_ps(x, cx);
      y = _mm_sub_ps(y, cy);
      z = _mm_sub_ps(z, cz);
      const __m128 q2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(x, x), _mm_mul_ps(y, y)), _mm_mul_ps(z, z));
      hit = _mm_or_ps(hit, _mm_cmplt_ps(q2, rr));
    }
    return _mm_movemask_ps(hit) != 0;
  }
#endif
  bool hit = false;
  for (std::size_t k = 0; k < m; ++k) hit |= (b[k].xyz - c).squaredNorm() < r2;
  return hit;
}
}  // namespace

// What one tracking slice's returns are tested against: the region's centre at the slice's mid
// time (world `cw`, sensor frame `cs`), its radii, and the ground cut under it.
struct Prefilter::Slice {
  bool turning = false;
  Eigen::Vector3d cw;
  Eigen::Vector3f cs, cwf, of;
  Eigen::Matrix3f Rm;
  float cs_norm = 0, r2 = 0, learn2 = 0, excl2 = 0, bg_noise = 0, mixed_depth = 0, mixed_above = 0, blind2 = 0;
  double r = 0, in2 = 0, sample_top = 0, ground_cut = 0, drop_z = 0, slope_x = 0, slope_y = 0;
  std::optional<double> ground;
  bool sample_ground = false;
  // Up to twice the margin above the ground (the ground-noise band, see WorldPoint::ground_noise):
  // computed at the first return that needs it, most slices have none in the region.
  mutable std::optional<double> coarse_top_value;
  double ground_margin = 0, ground_margin_sigma = 0, range_sigma = 0, angular_sigma = 0;

  // A tilted plane: the ground under a return differs from the ground under the centre by this.
  double tilt(const Eigen::Vector3f& q) const { return slope_x * (q.x() - cw.x()) + slope_y * (q.y() - cw.y()); }
  // A wide search region (lost track) reaches ground nearer the sensor, where steeper rays give
  // its points more z noise than at the MAV: below this the margin is computed for the point's
  // own ray.
  double coarse_top() const {
    if (!coarse_top_value)
      coarse_top_value =
          std::isfinite(ground_cut)
              ? *ground + 2.0 * std::max(ground_margin_sigma * std::hypot(range_sigma, angular_sigma * (cs_norm + r)),
                                         ground_margin)
              : ground_cut;
    return *coarse_top_value;
  }
};

Prefilter::Prefilter(const TrackerConfig& config, const SensorNoise& noise)
    : config_(&config),
      noise_(noise),
      odometry_(2.0 * config.streams.lf_window_s + 1.0),
      background_(config.background),
      countdown_(kBackgroundStride) {
  mount_R_ = config.sensor.pose.to_world(0.0).linear();
  cached_R_ = mount_R_;
}

double Prefilter::ground_margin_at(double range, double drop) const {
  return std::max(config_->extraction.ground_margin_sigma * noise_.ground_z_sigma(range, drop), 0.01);
}

void Prefilter::follow(const KalmanState& pred, const Eigen::Vector3d& center, double radius, double learn_lead,
                       const std::optional<GroundPlane>& plane) {
  const TrackerConfig& cfg = *config_;
  region_.t = pred.t;
  region_.p = center;
  region_.v = pred.v();
  region_.radius = radius;
  region_.learn_lead = learn_lead;
  const double d = (center - cfg.sensor.pose.position).norm();
  // The annulus must exclude the MAV even when the prediction is off by a few sigma.
  const double sp = std::sqrt(pred.P.topLeftCorner<3, 3>().trace());
  region_.annulus_inner = 0.5 * cfg.target.size.norm() + 3.0 * (noise_.point_sigma(d) + sp) + 0.05;
  // The ground cut's margin for ground points under the MAV (where no ground is known, it stays).
  if (auto g = ground_under(plane, local_ground_, center)) {
    const Eigen::Vector3d ray = Eigen::Vector3d(center.x(), center.y(), *g) - cfg.sensor.pose.position;
    region_.ground_margin = ground_margin_at(ray.norm(), std::abs(ray.z()));
  }
}

const Eigen::Matrix3d& Prefilter::rotation_at(TimeNs t) {
  const double yaw = odometry_.yaw(t);
  if (yaw != cached_yaw_) {
    // Robot yaw turns about the world z axis through the sensor: R = Rz(robot_yaw) R_mount.
    cached_R_ = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * mount_R_;
    cached_yaw_ = yaw;
  }
  return cached_R_;
}

void Prefilter::insert_search(std::span<const Point> pts, TimeNs t0, TimeNs t1, TimeNs collect_from,
                              const std::optional<GroundPlane>& plane, PointWindow& out) {
  const TrackerConfig& cfg = *config_;
  const bool turning = std::abs(odometry_.yaw(t1) - odometry_.yaw(t0)) > 1e-6;
  const Eigen::Matrix3f Rm = rotation_at(t0 + (t1 - t0) / 2).cast<float>();
  const Eigen::Vector3f of = cfg.sensor.pose.position.cast<float>();
  const float blind2 = static_cast<float>(noise_.min_range * noise_.min_range);
  const float range2 = static_cast<float>(cfg.acquisition.max_range * cfg.acquisition.max_range);
  const Eigen::Vector3d& sensor = cfg.sensor.pose.position;
  const double drop_z = sensor.z() - (plane ? plane->at(sensor.x(), sensor.y()) : 0.0);
  any_ = true;
  for (const Point& pt : pts) {
    if (pt.t < last_t_) {
      ++late_;
      continue;
    }
    last_t_ = pt.t;
    if (!pt.xyz.allFinite() || pt.is_no_return() || pt.xyz.squaredNorm() < blind2) continue;
    Eigen::Vector3f pw = Rm * pt.xyz + of;
    if (turning)
      pw = (Eigen::AngleAxisd(odometry_.yaw(pt.t), Eigen::Vector3d::UnitZ()).toRotationMatrix() * mount_R_ *
            pt.xyz.cast<double>())
               .cast<float>() +
           of;
    const Eigen::Vector3f rel = pw - of;
    if (cfg.background.enabled) background_.learn(rel, pt.t);
    const float range2_pt = rel.squaredNorm();
    if (pt.t < collect_from || range2_pt > range2) continue;
    const double range = std::sqrt(static_cast<double>(range2_pt));
    if (plane && pw.z() < plane->at(pw.x(), pw.y()) + ground_margin_at(range, drop_z)) continue;
    if (cfg.background.enabled &&
        background_.is_background(
            rel, static_cast<float>(3.0 * std::hypot(noise_.range_sigma, range * noise_.angular_sigma))))
      continue;
    out.push({pw, pt.t, false});
  }
}

Prefilter::Slice Prefilter::slice(TimeNs t0, TimeNs t1, const std::optional<GroundPlane>& plane) {
  const TrackerConfig& cfg = *config_;
  Slice s;
  const TimeNs tm = t0 + (t1 - t0) / 2;
  const double yaw0 = odometry_.yaw(t0), yaw1 = odometry_.yaw(t1);
  s.turning = std::abs(yaw1 - yaw0) > 1e-6;
  const Eigen::Matrix3d& Rw = rotation_at(tm);
  const Eigen::Vector3d origin = cfg.sensor.pose.position;
  s.cw = region_.p + region_.v * ns_to_s(tm - region_.t);
  // The region test runs in the sensor frame: one subtraction and a squared norm per point; only
  // points inside are transformed to the world.
  s.cs = (Rw.transpose() * (s.cw - origin)).cast<float>();
  s.cs_norm = s.cs.norm();
  s.r = region_.radius + region_.v.norm() * ns_to_s(t1 - t0) + std::abs(yaw1 - yaw0) * s.cs_norm;
  s.r2 = static_cast<float>(s.r * s.r);
  s.Rm = Rw.cast<float>();
  s.of = origin.cast<float>();
  s.ground = ground_under(plane, local_ground_, s.cw);
  s.sample_ground = !plane;
  s.slope_x = plane ? plane->slope_x : 0.0;
  s.slope_y = plane ? plane->slope_y : 0.0;
  s.in2 = region_.annulus_inner * region_.annulus_inner;
  // Ground samples must lie below the MAV's bottom (plus the point noise, so that the ground
  // under a MAV sitting on it still counts); a ground estimate above that bottom is not the
  // ground under the MAV and is not applied.
  const double half_h = 0.5 * cfg.target.size.z();
  s.ground_margin = region_.ground_margin;
  s.sample_top = s.cw.z() - half_h + 0.5 * s.ground_margin;
  s.ground_cut = s.ground && *s.ground < s.cw.z() - half_h + s.ground_margin ? *s.ground + s.ground_margin
                                                                             : -std::numeric_limits<double>::infinity();
  s.ground_margin_sigma = cfg.extraction.ground_margin_sigma;
  s.range_sigma = noise_.range_sigma;
  s.angular_sigma = noise_.angular_sigma;
  s.drop_z = origin.z() - (s.ground ? *s.ground : 0.0);
  s.blind2 = static_cast<float>(noise_.min_range * noise_.min_range);
  // The static-scene model learns from a margin around the region too, so that a wall is known
  // before the MAV reaches it; returns of the MAV itself (near the prediction) are never learned,
  // or a hovering MAV would become background.
  const double learn_r = s.r + (cfg.background.enabled ? region_.learn_lead : 0.0);
  s.learn2 = static_cast<float>(learn_r * learn_r);
  const double excl = 0.5 * cfg.target.size.norm() + cfg.background.exclusion;
  s.excl2 = static_cast<float>(excl * excl);
  s.bg_noise = static_cast<float>(3.0 * noise_.point_sigma(s.cs_norm));
  s.mixed_depth = static_cast<float>(cfg.background.mixed_depth);
  s.mixed_above = static_cast<float>((s.ground ? *s.ground : -std::numeric_limits<double>::infinity()) +
                                     cfg.target.size.z() + s.ground_margin);
  s.cwf = s.cw.cast<float>();
  return s;
}

void Prefilter::admit(const Slice& s, const Point& pt, float q2, PointWindow& out) {
  if (pt.is_no_return()) return;
  // The data sheet's blind zone: nothing nearer is a measurement of the MAV (or of anything).
  if (pt.xyz.squaredNorm() < s.blind2) return;
  Eigen::Vector3f pw;
  bool is_background = false, is_mixed = false;
  if (s.turning) {
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(odometry_.yaw(pt.t), Eigen::Vector3d::UnitZ()).toRotationMatrix() * mount_R_;
    pw = (R * pt.xyz.cast<double>()).cast<float>() + s.of;
  } else {
    pw = s.Rm * pt.xyz + s.of;
  }
  if (config_->background.enabled) {
    const Eigen::Vector3f rel = pw - s.of;
    if ((pw - s.cwf).squaredNorm() > s.excl2) background_.learn(rel, pt.t);
    if (!(q2 < s.r2)) return;
    is_background = background_.is_background(rel, s.bg_noise);
    const float gap = is_background ? 0.f : background_.gap_to_surface(rel);
    is_mixed = gap > 0;
    // A mixed echo lies between the MAV and a surface behind it, and the MAV lies within a pulse
    // length of that surface: the MAV's near side is in [surface - pulse length, this return],
    // and the return moves to the middle of that interval along its ray. Not for the ground: a
    // ground cell seen at grazing incidence spans metres of range (its learned range is no
    // surface position), and the ground model handles the ground under the MAV.
    if (is_mixed && config_->background.mixed_correction &&
        pw.z() + gap * rel.z() / rel.norm() - s.tilt(pw) > s.mixed_above)
      pw -= (0.5f * (s.mixed_depth - gap) / rel.norm()) * rel;
  } else if (!(q2 < s.r2)) {
    return;
  }
  const double dx = pw.x() - s.cw.x(), dy = pw.y() - s.cw.y();
  if (s.sample_ground && dx * dx + dy * dy >= s.in2 && pw.z() < s.sample_top) local_ground_.add(pt.t, pw.z());
  // Heights against the ground under the centre.
  const double z = pw.z() - s.tilt(pw);
  if (z < s.ground_cut) return;
  bool ground_noise = false;
  if (z < s.coarse_top()) {
    const double margin = ground_margin_at((pw - s.of).norm(), s.drop_z);
    if (z < *s.ground + margin) return;
    ground_noise = z < *s.ground + 2.0 * margin;
  }
  out.push({pw, pt.t, is_background, is_mixed, ground_noise});
}

void Prefilter::insert(std::span<const Point> pts, TimeNs t0, TimeNs t1, const std::optional<GroundPlane>& plane,
                       PointWindow& out) {
  const Slice s = slice(t0, t1, plane);
  const bool background = config_->background.enabled;
  any_ = true;
  // The loop's state lives in locals (registers) and is written back after it: this loop runs
  // once per return, and stores to members on every return cost a third of its instructions.
  TimeNs last_t = last_t_;
  unsigned countdown = countdown_;
  const float csx = s.cs.x(), csy = s.cs.y(), csz = s.cs.z();
  const auto insert_one = [&](const Point& pt) {
    if (pt.t < last_t) {  // out of order: the windows before it are closed
      ++late_;
      return;
    }
    last_t = pt.t;
    const float qx = pt.xyz.x() - csx, qy = pt.xyz.y() - csy, qz = pt.xyz.z() - csz;
    const float q2 = qx * qx + qy * qy + qz * qz;
    // Beyond the margin the background still learns from every kBackgroundStride-th return, so
    // that a column far from the MAV is known by the time a lost track's search reaches it.
    bool sampled = false;
    if (background && --countdown == 0) {
      countdown = kBackgroundStride;
      sampled = true;
    }
    if (!(q2 < s.learn2) && !(sampled && pt.xyz.allFinite())) return;  // also rejects NaN and Inf
    admit(s, pt, q2, out);
  };
  // Almost every return is far from the MAV and does nothing but advance the time and the
  // sampling countdown. Blocks of kBlock returns are tested together first; a block in time order
  // with no return inside the learning radius is skipped with exactly the state the per-return
  // path would leave (its sampled return, if any, still goes through that path). The block test
  // is conservative (a slightly larger radius), so rounding never decides what the per-return
  // test decides.
  const float block2 = s.learn2 * (1.f + 1e-4f) + 1e-6f;
  const auto insert_block = [&](const Point* b, std::size_t m) {
    bool ordered = b[0].t >= last_t;
    for (std::size_t k = 1; k < m; ++k) ordered &= b[k].t >= b[k - 1].t;
    if (!ordered || any_within(b, m, s.cs, block2)) {
      for (std::size_t k = 0; k < m; ++k) insert_one(b[k]);
      return;
    }
    if (background && countdown <= m) {
      const std::size_t k = countdown - 1;  // the block's sampled return (in order: it passes)
      countdown = 1;
      insert_one(b[k]);
      countdown -= static_cast<unsigned>(m - 1 - k);
    } else if (background) {
      countdown -= static_cast<unsigned>(m);
    }
    last_t = b[m - 1].t;
  };
  const std::size_t full = pts.size() - pts.size() % kBlock;
  for (std::size_t i = 0; i < full; i += kBlock) insert_block(pts.data() + i, kBlock);
  if (full < pts.size()) insert_block(pts.data() + full, pts.size() - full);
  last_t_ = last_t;
  countdown_ = countdown;
}

}  // namespace mavtrack
