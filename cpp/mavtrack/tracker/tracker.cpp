#include "mavtrack/tracker/tracker.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#if defined(__SSE2__)
#include <emmintrin.h>
#include <xmmintrin.h>
#endif

#include "mavtrack/core/pose.hpp"
#include "mavtrack/tracker/smoother.hpp"

namespace mavtrack {
namespace {
// Longest slice of a chunk processed with one region-of-interest centre: the prediction moves
// at most a few centimetres in this time.
constexpr TimeNs kMaxSliceNs = 5'000'000;
// Ground samples are taken from this long a window (several HF frames, short against the MAV's
// vertical motion while it takes off).
constexpr double kGroundWindowS = 0.5;
// m/s, 1 sigma: a MAV resting on the ground does not move.
constexpr double kLandedVelocitySigma = 0.05;
// m/s: a MAV touches down slower than this.
constexpr double kTouchdownSpeed = 1.0;
// The clutter density is averaged over this long (s): several frames of every stream.
constexpr double kClutterAverageS = 1.0;
// Compact the point buffer once this many dead points sit in front of it.
constexpr std::size_t kCompactAfter = 1 << 14;
// Far from the search region the background model learns from one return in this many.
constexpr unsigned kBackgroundStride = 32;
// Returns the prefilter tests together (see insert_slice).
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

// Change of track confidence per validation verdict.
constexpr double kConfidenceStep = 0.25;

double largest_sigma(const Eigen::Matrix3d& cov) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(es.eigenvalues().maxCoeff(), 0.0));
}

// The state `s` as an output estimate at time t.
Estimate estimate_of(TimeNs t, const KalmanState& s, TrackStatus status, StreamId stream) {
  Estimate e;
  e.t = t;
  e.p = s.p();
  e.v = s.v();
  e.cov_p = s.P.topLeftCorner<3, 3>();
  e.sigma = largest_sigma(e.cov_p);
  e.status = status;
  e.stream = stream;
  return e;
}
}  // namespace

Tracker::Tracker(TrackerConfig config)
    : config_(std::move(config)),
      spec_(&sensor_spec(config_.sensor)),
      density_(*spec_, config_.target_size, config_.target_reflectivity, config_.target_fill),
      policy_(config_, density_),
      extractor_(config_),
      kf_(config_.accel_psd, config_.fixed_lag_s),
      validator_(config_.validator, density_),
      fov_(config_.fov, *spec_, config_.sensor_pose),
      background_(config_.background),
      acquirer_(config_.acquisition, config_.target_size, config_.max_speed, config_.max_accel, *spec_,
                config_.range_noise) {
  buffer_.reserve(1 << 16);
  if (config_.ground_z) {
    plane_.emplace();
    plane_->height = *config_.ground_z;
  }
  mount_R_ = config_.sensor_pose.to_world(0.0).linear();
  cached_R_ = mount_R_;
  history_.reserve(1024);
}

std::optional<double> Tracker::ground_height(const Eigen::Vector3d& p) const {
  if (plane_) return plane_->at(p.x(), p.y());
  return ground_.height();
}

void Tracker::begin_ground_survey(TimeNs t, const std::optional<Eigen::Vector3d>& mav) {
  if (plane_ || config_.ground_survey_s <= 0) return;
  if (survey_) {  // a restart within the survey: it goes on, with the points it holds
    survey_mav_ = mav;
    return;
  }
  survey_.emplace(GroundSurveyConfig{}, config_.sensor_pose.position, config_.range_noise.value_or(spec_->range_noise),
                  deg_to_rad(spec_->angular_noise_deg));
  survey_end_ = t + s_to_ns(config_.ground_survey_s);
  survey_mav_ = mav;
  held_.clear();
}

void Tracker::end_ground_survey() {
  plane_ = survey_->estimate();
  survey_.reset();
  std::vector<Point> held;
  held.swap(held_);
  process_now(held);
}

void Tracker::initialize(TimeNs t, const Eigen::Vector3d& p_world, const Eigen::Vector3d& v) {
  background_.clear();
  acquiring_ = false;
  lock_t_.reset();
  start_track(t, p_world, v);
  begin_ground_survey(t, p_world);
}

void Tracker::clear_windows(TimeNs t) {
  buffer_.clear();
  begin_ = 0;
  history_.clear();
  ground_.clear();
  fov_.reset();
  streams_.clear();
  last_point_t_ = t;
}

void Tracker::start_search(TimeNs t) {
  background_.clear();
  acquirer_.clear();
  clear_windows(t);
  acquiring_ = true;
  lock_t_.reset();
  status_ = TrackStatus::lost;
  yaw_rate_ = 0;
  acq_start_ = t;
  acq_next_ = t + std::max<TimeNs>(s_to_ns(config_.acquisition.window_s), 1);
  begin_ground_survey(t, std::nullopt);
}

void Tracker::start_track(TimeNs t, const Eigen::Vector3d& p_world, const Eigen::Vector3d& v) {
  kf_.initialize(t, p_world, v, config_.initial_pos_sigma, config_.initial_vel_sigma);
  status_ = TrackStatus::tracking;
  stale_ = false;
  ground_state_ = GroundState::airborne;
  landed_ = false;
  last_measurement_t_ = t;
  fix_gate_ = config_.gate_sigma * std::sqrt(3.0) * config_.initial_pos_sigma + 0.5 * config_.target_size.norm() +
              config_.gate_margin;
  track_confidence_ = 0.5;
  failed_validations_ = 0;
  clear_windows(t);
  if (config_.mode == TrackerMode::adaptive) {
    streams_.push_back({StreamId::hf, t, 0, config_.hf.min_points});
    streams_.push_back({StreamId::mf, t, 0, config_.mf.min_points});
  } else {
    const double i = 1.0 / config_.fixed_hz;
    streams_.push_back({i <= config_.hf.max_integration_s ? StreamId::hf : StreamId::mf, t, i, config_.hf.min_points});
  }
  for (Stream& s : streams_) plan_next(s);
  lf_next_ = t + s_to_ns(config_.lf_period_s);
  refresh_reference(t);
  // The given state is the track's first estimate.
  Estimate e;
  e.t = t;
  e.p = p_world;
  e.v = v;
  e.cov_p = kf_.state().P.topLeftCorner<3, 3>();
  e.sigma = largest_sigma(e.cov_p);
  e.status = status_;
  e.stream = streams_.front().id;
  e.integration_s = 0;
  e.confidence = track_confidence_;
  estimates_.push_back(e);
}

void Tracker::add_odometry(TimeNs t, double robot_yaw) {
  if (!odometry_.empty() && t <= odometry_.back().first) return;
  // Keep the yaw continuous so that interpolation never crosses the +-pi cut.
  if (!odometry_.empty()) robot_yaw = odometry_.back().second + wrap_angle(robot_yaw - odometry_.back().second);
  odometry_.emplace_back(t, robot_yaw);
  // Points older than the longest window are never transformed again.
  const TimeNs keep = t - s_to_ns(2.0 * config_.lf_window_s + 1.0);
  std::size_t drop = 0;
  while (drop + 2 < odometry_.size() && odometry_[drop + 1].first < keep) ++drop;
  if (drop > 256) odometry_.erase(odometry_.begin(), odometry_.begin() + static_cast<std::ptrdiff_t>(drop));
}

double Tracker::robot_yaw(TimeNs t) const {
  if (odometry_.empty()) return 0.0;
  if (t <= odometry_.front().first) return odometry_.front().second;
  if (t >= odometry_.back().first) return odometry_.back().second;
  auto it = std::upper_bound(odometry_.begin(), odometry_.end(), t,
                             [](TimeNs x, const std::pair<TimeNs, double>& o) { return x < o.first; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double f = static_cast<double>(t - a.first) / static_cast<double>(b.first - a.first);
  return a.second + f * (b.second - a.second);
}

double Tracker::point_sigma(double distance) const {
  const double sr = config_.range_noise.value_or(spec_->range_noise);
  const double sa = distance * deg_to_rad(spec_->angular_noise_deg);
  return std::sqrt(sr * sr + sa * sa);
}

double Tracker::gate_radius(const KalmanState& pred, double integration_s) const {
  // sqrt(trace) bounds the largest sigma from above and is cheap.
  const double sp = std::sqrt(pred.P.topLeftCorner<3, 3>().trace());
  const double sv = std::sqrt(pred.P.bottomRightCorner<3, 3>().trace());
  const double r =
      config_.gate_sigma * (sp + 0.5 * integration_s * sv) + 0.5 * config_.target_size.norm() + config_.gate_margin;
  if (status_ == TrackStatus::tracking) return std::min(r, config_.gate_max_radius);
  // Coasting or lost: the white-noise covariance underrates a sustained manoeuvre over a long
  // gap, so the region also holds any deviation from the prediction by an acceleration up to
  // max_accel; it cannot have flown farther than its top speed allows since the last fix.
  const double since = std::max(0.0, ns_to_s(pred.t - last_measurement_t_)) + integration_s;
  return std::min(r + manoeuvre(since), fix_gate_ + config_.max_speed * since);
}

Eigen::Vector3d Tracker::above_ground(Eigen::Vector3d p) const {
  // A prediction coasting downwards must not take the search below the ground, where the ground
  // cut would no longer apply and ground points would be searched for the MAV.
  if (const auto g = ground_height(p)) p.z() = std::max(p.z(), *g + 0.5 * config_.target_size.z());
  return p;
}

bool Tracker::is_landed(const KalmanState& s, double margins) const {
  // Resting on the ground: the centre no higher than half the MAV's height above the ground plus
  // the ground's height noise there (the ground cut removes the MAV's lowest returns).
  const auto g = ground_height(s.p());
  return g && s.p().z() - *g <= 0.5 * config_.target_size.z() + margins * ground_margin_;
}

double Tracker::ground_margin_at(double range, double drop) const {
  // Range noise projects onto z with the sine of the ray's elevation, angular noise with its
  // cosine (grazing rays see the ground with little z noise).
  const double sr = config_.range_noise.value_or(spec_->range_noise), sa = deg_to_rad(spec_->angular_noise_deg);
  range = std::max(range, 1e-3);
  const double sin_e = std::clamp(drop / range, 0.0, 1.0), cos_e = std::sqrt(1.0 - sin_e * sin_e);
  return std::max(config_.ground_margin_sigma * std::hypot(sr * sin_e, range * sa * cos_e), 0.01);
}

double Tracker::lost_after_s() const {
  return config_.mode == TrackerMode::fixed ? std::max(config_.lost_after_s, 3.0 / config_.fixed_hz)
                                            : config_.lost_after_s;
}

double Tracker::manoeuvre(double since) const { return 0.5 * config_.max_accel * since * since; }

Eigen::Vector3d Tracker::projected_extent(const Eigen::Vector3d& los, double distance) const {
  return mavtrack::projected_extent(config_.target_size, los, distance, footprint_rad());
}

Eigen::Matrix3d Tracker::measurement_covariance(const Extraction& ex, double distance) const {
  // In the line-of-sight frame (depth, across horizontally, across upwards). Per axis: the larger
  // of the cluster's own spread and the spread of points uniformly covering the MAV's projected
  // extent (a few points cannot estimate their own spread), plus per-point noise, over n. Across
  // the line of sight a short frame of a Livox pattern may cover only part of the MAV: the centre
  // then lies anywhere within the uncovered part, uniformly: (W - covered)^2 / 12. One point has
  // the whole MAV as its uncertainty.
  const Eigen::Vector3d W = projected_extent(ex.los_basis.col(0), distance);
  const double n = ex.points;
  const double sp = point_sigma(distance);
  Eigen::Vector3d var;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d e = ex.los_basis.col(k);
    const double spread = e.dot(ex.spread * e);
    var[k] = (std::max(spread, W[k] * W[k] / 12.0) + sp * sp) / n;
    // n uniform samples of a width W span W (n - 1) / (n + 1) on average, a shortfall the first
    // term already holds; only coverage missing beyond it is the pattern's.
    if (k > 0) var[k] += std::pow(std::max(W[k] * (n - 1) / (n + 1) - ex.extent[k], 0.0), 2) / 12.0;
  }
  // Returns just in front of a learned surface may be mixed with it: their depth lies anywhere up
  // to the pulse length behind the MAV, a bias shared by all of them (not reduced by n).
  const double mixed = static_cast<double>(ex.mixed) / n;
  var[0] += mixed * config_.background.mixed_depth * config_.background.mixed_depth / 12.0;
  return ex.los_basis * var.asDiagonal() * ex.los_basis.transpose() +
         config_.measurement_floor * config_.measurement_floor * Eigen::Matrix3d::Identity();
}

void Tracker::refresh_reference(TimeNs t) {
  const KalmanState pred = kf_.predict(t);
  ref_t_ = t;
  ref_p_ = above_ground(pred.p());
  ref_v_ = pred.v();
  double longest = 0;
  for (const Stream& s : streams_) longest = std::max(longest, s.integration_s);
  // The union of the streams' regions: the widest gate plus the validator's corridor.
  roi_radius_ = gate_radius(pred, longest) + config_.validator.corridor_margin;
  // The search region of a lost track grows (up to max_speed): the static scene must
  // be learned wherever the region will reach within min_static_s, or the region reaches a crate
  // or a column before it is background and the parts of it a frame covers are MAV-sized.
  learn_lead_ = config_.background.learn_margin;
  if (status_ == TrackStatus::lost) {
    const KalmanState ahead = kf_.predict(t + s_to_ns(config_.background.min_static_s));
    learn_lead_ =
        std::max(learn_lead_, gate_radius(ahead, longest) - gate_radius(pred, longest) + (ahead.p() - pred.p()).norm());
  }
  const double half_diag = 0.5 * config_.target_size.norm();
  const double d = (ref_p_ - config_.sensor_pose.position).norm();
  // The annulus must exclude the MAV even when the prediction is off by a few sigma.
  const double sp = std::sqrt(pred.P.topLeftCorner<3, 3>().trace());
  annulus_inner_ = half_diag + 3.0 * (point_sigma(d) + sp) + 0.05;
  // The ground cut's margin for ground points under the MAV.
  if (auto g = ground_height(ref_p_)) {
    const Eigen::Vector3d ray = Eigen::Vector3d(ref_p_.x(), ref_p_.y(), *g) - config_.sensor_pose.position;
    ground_margin_ = ground_margin_at(ray.norm(), std::abs(ray.z()));
  }
}

void Tracker::plan_next(Stream& s) {
  const KalmanState pred = kf_.predict(s.t_end);
  const double distance = (pred.p() - config_.sensor_pose.position).norm();
  const double speed = pred.v().norm();
  IntegrationDecision d;
  if (config_.mode == TrackerMode::fixed) {
    d.stream = s.id;
    d.integration_s = s.integration_s;
    d.distance = distance;
    d.speed = speed;
    d.expected_points = density_.expected_points(distance, d.integration_s, speed);
    d.density_reached = d.expected_points >= s.min_points * config_.density_safety;
  } else {
    d = s.id == StreamId::hf ? policy_.hf(distance, speed) : policy_.mf(distance, speed);
  }
  d.t = s.t_end;
  // A degenerate configuration (accepted limits that make the density model overflow) must not
  // stop the streams: fall back to the stream's shortest window.
  if (!std::isfinite(d.integration_s) || d.integration_s <= 0)
    d.integration_s = s.id == StreamId::hf ? config_.hf.min_integration_s : config_.mf.min_integration_s;
  s.integration_s = d.integration_s;
  s.t_end += std::max<TimeNs>(s_to_ns(d.integration_s), 1);
  decisions_.push_back(d);
}

TimeNs Tracker::next_event() const {
  if (acquiring_) return acq_next_;
  TimeNs t = lf_next_;
  for (const Stream& s : streams_) t = std::min(t, s.t_end);
  return t;
}

void Tracker::process(std::span<const Point> chunk) {
  if (!initialized()) return;
  if (!survey_) return process_now(chunk);
  // Surveying the ground: every point is held (and processed once the plane is known), those of
  // the static scene are surveyed. The MAV's own returns near a known start are left out.
  const double excl = 0.5 * config_.target_size.norm() + config_.background.exclusion;
  const float blind2 = static_cast<float>(spec_->min_range * spec_->min_range);
  for (std::size_t i = 0; i < chunk.size(); ++i) {
    const Point& pt = chunk[i];
    if (pt.t >= survey_end_) {
      end_ground_survey();
      return process_now(chunk.subspan(i));
    }
    held_.push_back(pt);
    if (!pt.xyz.allFinite() || pt.is_no_return() || pt.xyz.squaredNorm() < blind2) continue;
    const Eigen::Vector3d pw = rotation_at(pt.t) * pt.xyz.cast<double>() + config_.sensor_pose.position;
    if (survey_mav_ && (pw - *survey_mav_).norm() < excl) continue;
    survey_->add(pw.cast<float>());
  }
}

void Tracker::process_now(std::span<const Point> chunk) {
  std::size_t i = 0;
  const std::size_t n = chunk.size();
  while (i < n) {
    // Every frame whose window ends at or before this point is complete.
    run_events_until(chunk[i].t);
    // Slices lie on a fixed time grid, cut at the events: what a point meets depends on its time
    // alone, never on how the stream was cut into chunks.
    // (Saturated at the ends of the time range, where only corrupt times lie.)
    constexpr TimeNs kMin = std::numeric_limits<TimeNs>::min(), kMax = std::numeric_limits<TimeNs>::max();
    const TimeNs t = chunk[i].t;
    const TimeNs cell = t < kMin + kMaxSliceNs ? kMin : kMaxSliceNs * (t / kMaxSliceNs - (t % kMaxSliceNs < 0 ? 1 : 0));
    const TimeNs stop = std::min(next_event(), cell > kMax - kMaxSliceNs ? kMax : cell + kMaxSliceNs);
    const auto first = chunk.begin() + static_cast<std::ptrdiff_t>(i);
    const auto last = std::partition_point(first, chunk.end(), [&](const Point& p) { return p.t < stop; });
    const auto j = std::max<std::size_t>(static_cast<std::size_t>(last - chunk.begin()), i + 1);
    if (acquiring_)
      insert_search_slice(chunk.subspan(i, j - i), cell, stop - 1);
    else
      insert_slice(chunk.subspan(i, j - i), cell, stop - 1);
    i = j;
  }
}

void Tracker::finish() {
  if (!initialized()) return;
  if (survey_) end_ground_survey();
  if (!any_point_) return;
  run_events_until(last_point_t_ + 1);
}

void Tracker::run_events_until(TimeNs t) {
  while (next_event() <= t) {
    const TimeNs e = next_event();
    if (acquiring_) {
      run_acquisition(e);
      continue;
    }
    bool ran = false;
    for (Stream& s : streams_)
      if (s.t_end == e) {
        run_frame(s);
        ran = true;
        break;
      }
    if (!ran) run_validation(e);
  }
}

const Eigen::Matrix3d& Tracker::rotation_at(TimeNs t) {
  const double yaw = robot_yaw(t);
  if (yaw != cached_yaw_) {
    // Robot yaw turns about the world z axis through the sensor: R = Rz(robot_yaw) R_mount.
    cached_R_ = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * mount_R_;
    cached_yaw_ = yaw;
  }
  return cached_R_;
}

void Tracker::insert_search_slice(std::span<const Point> pts, TimeNs t0, TimeNs t1) {
  const bool turning = std::abs(robot_yaw(t1) - robot_yaw(t0)) > 1e-6;
  const Eigen::Matrix3f Rm = rotation_at(t0 + (t1 - t0) / 2).cast<float>();
  const Eigen::Vector3f of = config_.sensor_pose.position.cast<float>();
  const float blind2 = static_cast<float>(spec_->min_range * spec_->min_range);
  const float range2 = static_cast<float>(config_.acquisition.max_range * config_.acquisition.max_range);
  // Nothing is foreground before the static scene has been seen for min_static_s: only learn.
  const TimeNs collect_from = acq_start_ + s_to_ns(config_.background.min_static_s);
  const double sr = config_.range_noise.value_or(spec_->range_noise), sa = deg_to_rad(spec_->angular_noise_deg);
  const double drop_z = config_.sensor_pose.position.z() -
                        (plane_ ? plane_->at(config_.sensor_pose.position.x(), config_.sensor_pose.position.y()) : 0.0);
  any_point_ = true;
  for (const Point& pt : pts) {
    if (pt.t < last_point_t_) continue;
    last_point_t_ = pt.t;
    if (!pt.xyz.allFinite() || pt.is_no_return() || pt.xyz.squaredNorm() < blind2) continue;
    Eigen::Vector3f pw = Rm * pt.xyz + of;
    if (turning)
      pw = (Eigen::AngleAxisd(robot_yaw(pt.t), Eigen::Vector3d::UnitZ()).toRotationMatrix() * mount_R_ *
            pt.xyz.cast<double>())
               .cast<float>() +
           of;
    const Eigen::Vector3f rel = pw - of;
    if (config_.background.enabled) background_.learn(rel, pt.t);
    const float range2_pt = rel.squaredNorm();
    if (pt.t < collect_from || range2_pt > range2) continue;
    const double range = std::sqrt(static_cast<double>(range2_pt));
    if (plane_ && pw.z() < plane_->at(pw.x(), pw.y()) + ground_margin_at(range, drop_z)) continue;
    if (config_.background.enabled &&
        background_.is_background(rel, static_cast<float>(3.0 * std::hypot(sr, range * sa))))
      continue;
    buffer_.push_back({pw, pt.t, false});
  }
}

void Tracker::run_acquisition(TimeNs t_end) {
  const TimeNs window_ns = std::max<TimeNs>(s_to_ns(config_.acquisition.window_s), 1);
  acq_next_ = t_end + window_ns;
  const std::span<const WorldPoint> pts = window(t_end - window_ns, t_end);
  const std::optional<AcquisitionLock> lock = acquirer_.step(pts, t_end, config_.sensor_pose.position, density_);
  if (lock) {
    acquiring_ = false;
    if (!lock_t_) lock_t_ = t_end;
    start_track(lock->t, lock->p, lock->v);
    return;
  }
  // Only the current window is ever searched.
  const auto b = buffer_.begin() + static_cast<std::ptrdiff_t>(begin_);
  begin_ = static_cast<std::size_t>(
      std::partition_point(b, buffer_.end(), [&](const WorldPoint& p) { return p.t < t_end; }) - buffer_.begin());
  if (begin_ > kCompactAfter && begin_ > buffer_.size() / 2) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(begin_));
    begin_ = 0;
  }
}

void Tracker::insert_slice(std::span<const Point> pts, TimeNs t0, TimeNs t1) {
  const TimeNs tm = t0 + (t1 - t0) / 2;
  const double yaw0 = robot_yaw(t0), yaw1 = robot_yaw(t1);
  const bool turning = std::abs(yaw1 - yaw0) > 1e-6;
  const Eigen::Matrix3d& Rw = rotation_at(tm);
  const Eigen::Vector3d origin = config_.sensor_pose.position;
  const Eigen::Vector3d cw = ref_p_ + ref_v_ * ns_to_s(tm - ref_t_);
  // The region-of-interest test runs in the sensor frame: one subtraction and a squared norm
  // per point; only points inside are transformed to the world.
  const Eigen::Vector3f cs = (Rw.transpose() * (cw - origin)).cast<float>();
  const double r = roi_radius_ + ref_v_.norm() * ns_to_s(t1 - t0) + std::abs(yaw1 - yaw0) * cs.norm();
  const float r2 = static_cast<float>(r * r);
  const Eigen::Matrix3f Rm = Rw.cast<float>();
  const Eigen::Vector3f of = origin.cast<float>();
  const std::optional<double> ground = ground_height(cw);
  const bool sample_ground = !plane_;
  // A tilted plane: the ground under a return differs from the ground under the centre by this.
  const double slope_x = plane_ ? plane_->slope_x : 0.0, slope_y = plane_ ? plane_->slope_y : 0.0;
  const auto tilt = [&](const Eigen::Vector3f& q) { return slope_x * (q.x() - cw.x()) + slope_y * (q.y() - cw.y()); };
  const double in2 = annulus_inner_ * annulus_inner_;
  // Ground samples must lie below the MAV's bottom (plus the point noise, so that the ground
  // under a MAV sitting on it still counts); a ground estimate above that bottom is not the
  // ground under the MAV and is not applied.
  const double half_h = 0.5 * config_.target_size.z();
  const double sample_top = cw.z() - half_h + 0.5 * ground_margin_;
  const double ground_cut = ground && *ground < cw.z() - half_h + ground_margin_
                                ? *ground + ground_margin_
                                : -std::numeric_limits<double>::infinity();
  // A wide search region (lost track) reaches ground nearer the sensor, where steeper rays give
  // its points more z noise than at the MAV: below `coarse_top` the margin is computed for the
  // point's own ray.
  const double sr = config_.range_noise.value_or(spec_->range_noise), sa = deg_to_rad(spec_->angular_noise_deg);
  // Computed at the first return that needs it: most slices have none in the search region.
  // Up to twice the margin above the ground (the ground-noise band, see WorldPoint::ground_noise).
  std::optional<double> coarse_top_value;
  const auto coarse_top = [&] {
    if (!coarse_top_value)
      coarse_top_value =
          std::isfinite(ground_cut)
              ? *ground +
                    2.0 * std::max(config_.ground_margin_sigma * std::hypot(sr, sa * (cs.norm() + r)), ground_margin_)
              : ground_cut;
    return *coarse_top_value;
  };
  const double drop_z = origin.z() - (ground ? *ground : 0.0);
  const float blind2 = static_cast<float>(spec_->min_range * spec_->min_range);
  // The static-scene model learns from a margin around the search region too, so that a wall is
  // known before the MAV reaches it; returns of the MAV itself (near the prediction) are never
  // learned, or a hovering MAV would become background.
  const bool background = config_.background.enabled;
  const double learn_r = r + (background ? learn_lead_ : 0.0);
  const float learn2 = static_cast<float>(learn_r * learn_r);
  const double excl = 0.5 * config_.target_size.norm() + config_.background.exclusion;
  const float excl2 = static_cast<float>(excl * excl);
  const float bg_noise = static_cast<float>(3.0 * point_sigma(cs.norm()));
  const auto mixed_depth = static_cast<float>(config_.background.mixed_depth);
  const auto mixed_above = static_cast<float>((ground ? *ground : -std::numeric_limits<double>::infinity()) +
                                              config_.target_size.z() + ground_margin_);
  const Eigen::Vector3f cwf = cw.cast<float>();
  any_point_ = true;
  // The loop's state lives in locals (registers) and is written back after it: this loop runs
  // once per return, and stores to members on every return cost a third of its instructions.
  TimeNs last_t = last_point_t_;
  unsigned countdown = background_countdown_;
  const float csx = cs.x(), csy = cs.y(), csz = cs.z();
  // A return within the learning radius, or sampled for the background beyond it.
  const auto insert_admitted = [&](const Point& pt, float q2) {
    if (pt.is_no_return()) return;
    // The data sheet's blind zone: nothing nearer is a measurement of the MAV (or of anything).
    if (pt.xyz.squaredNorm() < blind2) return;
    Eigen::Vector3f pw;
    bool is_background = false, is_mixed = false;
    if (turning) {
      const Eigen::Matrix3d R =
          Eigen::AngleAxisd(robot_yaw(pt.t), Eigen::Vector3d::UnitZ()).toRotationMatrix() * mount_R_;
      pw = (R * pt.xyz.cast<double>()).cast<float>() + of;
    } else {
      pw = Rm * pt.xyz + of;
    }
    if (background) {
      const Eigen::Vector3f rel = pw - of;
      if ((pw - cwf).squaredNorm() > excl2) background_.learn(rel, pt.t);
      if (!(q2 < r2)) return;
      is_background = background_.is_background(rel, bg_noise);
      const float gap = is_background ? 0.f : background_.gap_to_surface(rel);
      is_mixed = gap > 0;
      // A mixed echo lies between the MAV and a surface behind it, and the MAV lies within a pulse
      // length of that surface: the MAV's near side is in [surface - pulse length, this return],
      // and the return moves to the middle of that interval along its ray. Not for the ground:
      // a ground cell seen at grazing incidence spans metres of range (its learned range is no
      // surface position), and the ground model handles the ground under the MAV.
      if (is_mixed && config_.background.mixed_correction &&
          pw.z() + gap * rel.z() / rel.norm() - tilt(pw) > mixed_above)
        pw -= (0.5f * (mixed_depth - gap) / rel.norm()) * rel;
    } else if (!(q2 < r2)) {
      return;
    }
    const double dx = pw.x() - cw.x(), dy = pw.y() - cw.y();
    if (sample_ground && dx * dx + dy * dy >= in2 && pw.z() < sample_top) ground_.add(pt.t, pw.z());
    // Heights against the ground under the centre.
    const double z = pw.z() - tilt(pw);
    if (z < ground_cut) return;
    bool ground_noise = false;
    if (z < coarse_top()) {
      const double margin = ground_margin_at((pw - of).norm(), drop_z);
      if (z < *ground + margin) return;
      ground_noise = z < *ground + 2.0 * margin;
    }
    buffer_.push_back({pw, pt.t, is_background, is_mixed, ground_noise});
  };
  const auto insert_one = [&](const Point& pt) {
    if (pt.t < last_t) return;  // out of order: the windows before it are closed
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
    if (!(q2 < learn2) && !(sampled && pt.xyz.allFinite())) return;  // also rejects NaN and Inf
    insert_admitted(pt, q2);
  };
  // Almost every return is far from the MAV and does nothing but advance the time and the
  // sampling countdown. Blocks of kBlock returns are tested together first; a block in time order
  // with no return inside the learning radius is skipped with exactly the state the per-return
  // path would leave (its sampled return, if any, still goes through that path). The block test
  // is conservative (a slightly larger radius), so rounding never decides what the per-return
  // test decides.
  const float block2 = learn2 * (1.f + 1e-4f) + 1e-6f;
  const auto insert_block = [&](const Point* b, std::size_t m) {
    bool ordered = b[0].t >= last_t;
    for (std::size_t k = 1; k < m; ++k) ordered &= b[k].t >= b[k - 1].t;
    if (!ordered || any_within(b, m, cs, block2)) {
      for (std::size_t k = 0; k < m; ++k) insert_one(b[k]);
      return;
    }
    if (background && countdown <= m) {
      const std::size_t s = countdown - 1;  // the block's sampled return (in order: it passes)
      countdown = 1;
      insert_one(b[s]);
      countdown -= static_cast<unsigned>(m - 1 - s);
    } else if (background) {
      countdown -= static_cast<unsigned>(m);
    }
    last_t = b[m - 1].t;
  };
  const std::size_t full = pts.size() - pts.size() % kBlock;
  for (std::size_t i = 0; i < full; i += kBlock) insert_block(pts.data() + i, kBlock);
  if (full < pts.size()) insert_block(pts.data() + full, pts.size() - full);
  last_point_t_ = last_t;
  background_countdown_ = countdown;
}

std::span<const WorldPoint> Tracker::window(TimeNs from, TimeNs to) const {
  const auto b = buffer_.begin() + static_cast<std::ptrdiff_t>(begin_);
  const auto lo = std::partition_point(b, buffer_.end(), [&](const WorldPoint& p) { return p.t < from; });
  const auto hi = std::partition_point(lo, buffer_.end(), [&](const WorldPoint& p) { return p.t < to; });
  return {buffer_.data() + (lo - buffer_.begin()), static_cast<std::size_t>(hi - lo)};
}

void Tracker::trim_buffer(TimeNs t) {
  double longest = config_.lf_window_s;
  for (const Stream& s : streams_) longest = std::max(longest, s.integration_s);
  const TimeNs keep = t - s_to_ns(longest + 0.05);
  const auto b = buffer_.begin() + static_cast<std::ptrdiff_t>(begin_);
  begin_ = static_cast<std::size_t>(
      std::partition_point(b, buffer_.end(), [&](const WorldPoint& p) { return p.t < keep; }) - buffer_.begin());
  if (begin_ > kCompactAfter && begin_ > buffer_.size() / 2) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(begin_));
    begin_ = 0;
  }
  std::size_t drop = 0;
  const TimeNs keep_states = t - s_to_ns(config_.lf_window_s + 0.5);
  while (drop < history_.size() && history_[drop].t < keep_states) ++drop;
  if (drop > 64) history_.erase(history_.begin(), history_.begin() + static_cast<std::ptrdiff_t>(drop));
}

void Tracker::update_status(TimeNs t) {
  const KalmanState pred = kf_.predict(t);
  const double since = ns_to_s(t - last_measurement_t_);
  // The manoeuvre allowance of the search region (a 3-sigma deviation) also counts here: a
  // prediction coasting through a hard turn is off by far more than its white-noise sigma.
  // A landed MAV can only take off, and its returns then appear above it, inside the gate.
  const double man = landed_ ? 0.0 : manoeuvre(since) / config_.gate_sigma;
  const double sigma = std::sqrt(pred.P.topLeftCorner<3, 3>().trace() / 3.0 + man * man);
  double coast = config_.coast_after_s;
  // One measurement per frame at best: the rules scale with the frame period.
  if (config_.mode == TrackerMode::fixed) coast = std::max(coast, 1.5 / config_.fixed_hz);
  const double lost = lost_after_s();
  TrackStatus next = TrackStatus::tracking;
  if (since > lost || sigma > config_.lost_pos_sigma)
    next = TrackStatus::lost;
  else if (since > coast)
    next = TrackStatus::coasting;
  if (next == TrackStatus::lost && status_ != TrackStatus::lost) fov_.reset();
  if (next == TrackStatus::lost && !stale_ && since > 2.0 * lost) {
    // Lost for long: the velocity no longer predicts anything. The search centre stops where the
    // prediction is, keeping the position uncertainty it has grown to (restarting it small
    // would shrink the search region around a stale position).
    kf_.initialize(t, above_ground(pred.p()), Eigen::Vector3d::Zero(), largest_sigma(pred.P.topLeftCorner<3, 3>()),
                   config_.initial_vel_sigma);
    stale_ = true;
  }
  status_ = next;
}

void Tracker::run_frame(Stream& s) {
  const TimeNs to = s.t_end;
  const TimeNs from = to - s_to_ns(s.integration_s);
  const TimeNs t_ref = from + (to - from) / 2;
  const std::span<const WorldPoint> pts = window(from, to);
  const KalmanState pred = kf_.predict(t_ref);
  const Eigen::Vector3d origin = config_.sensor_pose.position;
  const double distance = (pred.p() - origin).norm();

  const double half_diag = 0.5 * config_.target_size.norm();
  // A frame is accepted with any MAV-sized cluster (the extractor's size test) of at least
  // min_cluster_points: the density model may over-predict (a dark MAV, the sparse centre of a
  // Livox pattern), and a rule requiring its count would reject every frame the online
  // calibration needs to correct it. A cluster below the stream's minimum count is weak evidence
  // (a few noise returns of the ground or a wall are MAV-sized too): it must also pass the
  // innovation test.
  const bool searching = status_ == TrackStatus::lost;
  // The returns of a MAV on the ground may all lie in the ground-noise band (a Tello is 41 mm
  // tall): they count for a track predicted there (up to the band's top, as such returns scatter
  // its centre about the resting band's edge) no faster than a touchdown, and for no other.
  const bool ground_noise_ok = is_landed(pred, 2.0) && pred.v().norm() <= kTouchdownSpeed;
  const Extraction* exp = nullptr;
  double gate = 0;  // radius of the gate the extraction searched (not while lost)
  if (searching) {
    // Lost: every MAV-sized cluster of the search region is a candidate. A single point in a
    // region this large is too often clutter: at least two.
    ReacquireInput rq;
    rq.center = above_ground(pred.p());
    rq.radius = gate_radius(pred, s.integration_s);
    // The manoeuvre allowance counts as a 3-sigma spread in the candidates' Mahalanobis test.
    const double man = manoeuvre(std::max(0.0, ns_to_s(t_ref - last_measurement_t_))) / config_.gate_sigma;
    rq.cov = pred.P.topLeftCorner<3, 3>() + man * man * Eigen::Matrix3d::Identity();
    rq.sensor_origin = origin;
    rq.point_sigma = point_sigma(distance);
    rq.min_points = 2;
    rq.stream_min_points = s.min_points;
    rq.density = &density_;
    rq.integration_s = s.integration_s;
    rq.max_mahalanobis = config_.nis_gate;
    rq.accept_ground_noise = ground_noise_ok;
    if (const auto g = ground_height(rq.center)) rq.min_z = *g + 0.5 * config_.target_size.z();
    // The size test across the line of sight of the tracking gate (max_extent below), with the
    // MAV's top speed for its unknown velocity over a slice of the shortest HF frame.
    rq.footprint_rad = footprint_rad();
    rq.noise_rad = 6.0 * deg_to_rad(spec_->angular_noise_deg);
    rq.max_speed = config_.max_speed;
    rq.slice_s = config_.hf.min_integration_s;
    exp = &extractor_.reacquire(pts, rq);
  } else {
    ExtractionInput in;
    in.p_pred = pred.p();
    in.v = pred.v();
    in.t_ref = t_ref;
    in.gate_radius = gate_radius(pred, s.integration_s);
    in.sensor_origin = origin;
    in.point_sigma = point_sigma(distance);
    in.accept_ground_noise = ground_noise_ok;
    // The MAV's outline across the line of sight, plus 6 sigma of angular noise and the smear a
    // 1-sigma velocity error leaves over the frame: a wider cluster is not the MAV alone.
    const auto max_extent = [&](const KalmanState& k, double duration) {
      const Eigen::Vector3d W = projected_extent((k.p() - origin).normalized(), distance);
      const double slack = 6.0 * distance * deg_to_rad(spec_->angular_noise_deg) +
                           std::sqrt(k.P.bottomRightCorner<3, 3>().trace()) * duration;
      return Eigen::Vector2d(W[1] + slack, W[2] + slack);
    };
    in.max_extent = max_extent(pred, s.integration_s);
    // Twice the lost search's count bound (Extractor::reacquire), from the prediction's range.
    const auto max_points = [&](double duration) {
      const double expected = density_.expected_points(distance, duration, pred.v().norm());
      const double bound = 2.0 * config_.acquisition.max_count_ratio * std::max(expected, double(s.min_points));
      // Unbounded (also NaN) at a prediction on the sensor itself: no bound then.
      return bound < std::numeric_limits<int>::max() ? static_cast<int>(bound) : std::numeric_limits<int>::max();
    };
    in.max_points = max_points(s.integration_s);
    exp = &extractor_.extract(pts, in);
    gate = in.gate_radius;
    // MF is the persistent, accurate stream: a dense frame that still covers only part of a
    // large MAV across the line of sight (the rosette's petals sweep over it) is widened to the
    // longest MF window, which usually covers all of it.
    const double w_min = std::min(config_.target_size.x(), config_.target_size.y());
    if (s.id == StreamId::mf && config_.mode == TrackerMode::adaptive && exp->found && exp->points >= s.min_points &&
        exp->extent[1] < w_min && s.integration_s < config_.mf.max_integration_s) {
      const TimeNs wide_from = to - s_to_ns(config_.mf.max_integration_s);
      in.t_ref = wide_from + (to - wide_from) / 2;
      const KalmanState wide = kf_.predict(in.t_ref);
      in.p_pred = wide.p();
      in.v = wide.v();
      in.gate_radius = gate_radius(wide, config_.mf.max_integration_s);
      in.max_extent = max_extent(wide, config_.mf.max_integration_s);
      in.max_points = max_points(config_.mf.max_integration_s);
      exp = &extractor_.extract(window(wide_from, to), in);
      gate = in.gate_radius;
    }
  }
  const Extraction& ex = *exp;
  if (gate > 0) {
    const double volume = 4.0 / 3.0 * std::numbers::pi * gate * gate * gate;
    const double alpha = std::min(1.0, s.integration_s / kClutterAverageS);
    clutter_density_ += alpha * (ex.rivals / (volume * s.integration_s) - clutter_density_);
  }
  int used = 0;
  // A reacquired cluster has passed the count test for its own range already.
  if (ex.found && ex.points >= config_.min_cluster_points) {
    Measurement m;
    m.t = ex.t_mean;
    m.z = ex.centroid;
    m.R = measurement_covariance(ex, distance);
    if (config_.flat_coverage && density_.expected_points(distance, s.integration_s, pred.v().norm()) >= s.min_points) {
      // A dense frame (the pattern puts the stream's count on the MAV or more) whose span across
      // the line of sight is shorter than the MAV's narrowest outline covers it along the few
      // scan lines that crossed it, and a rosette's next frames cross the same part of a large
      // MAV again: their errors across the line of sight are shared, frame after frame. A
      // Gaussian about each frame's span would pull the track to that part; a flat likelihood
      // only keeps the centre where the MAV's outline (its widest, the yaw being unknown) still
      // fits around the span. The span's ends are blurred by the points' angular noise and by
      // the smear a 1-sigma velocity error leaves over the frame. Sparse frames are independent
      // samples of the MAV and a frame spanning its outline locates it: the Gaussian holds.
      const Eigen::Vector3d W = projected_extent(ex.los_basis.col(0), distance);
      const Eigen::Vector3d& sz = config_.target_size;
      const double sin_e = std::abs(ex.los_basis(2, 0)), cos_e = std::sqrt(std::max(0.0, 1.0 - sin_e * sin_e));
      const double side = std::min(sz.x(), sz.y());
      const Eigen::Vector2d narrowest(side, sz.z() * cos_e + side * sin_e);
      const double edge = 2.0 * distance * deg_to_rad(spec_->angular_noise_deg) +
                          0.5 * std::sqrt(pred.P.bottomRightCorner<3, 3>().trace()) * s.integration_s;
      m.basis = ex.los_basis;
      for (int k = 0; k < 2; ++k) {
        const double covered = ex.extent[k + 1];
        m.half_span[k] =
            covered < narrowest[k] ? 0.5 * (W[k + 1] - covered) + edge : std::numeric_limits<double>::infinity();
        m.bounded = m.bounded || covered < narrowest[k];
      }
    }
    // Innovation test against the prediction at the measurement's time.
    const KalmanState at = kf_.predict(m.t);
    const Eigen::Vector3d y = m.z - at.p();
    const Eigen::Matrix3d S = at.P.topLeftCorner<3, 3>() + m.R;
    const double nis = y.dot(S.ldlt().solve(y));
    // The innovation test guards single points (one return inside a gate of several sigma may be
    // clutter) and the grown gates of coasting and lost tracks. While tracking, a MAV-sized
    // cluster with the stream's full count in the capped gate is the MAV even when a manoeuvre
    // has made the prediction overconfident; rejecting it would lose the track.
    // A cluster below the stream's count must also be likelier the MAV than clutter: the MAV's
    // detection probability times the innovation's density against the density of the other
    // MAV-sized clusters the gate holds. Lone returns of a wall the background model has not
    // learned yet lie as alone as a far MAV's; among many of them only one near the prediction
    // counts. Without such rivals (open space) the test passes whatever the innovation.
    bool likelier_mav = true;
    if (!searching && ex.points < s.min_points && clutter_density_ > 0) {
      const double expected = density_.expected_points(distance, s.integration_s, pred.v().norm());
      const double p_detect = std::max(1.0 - std::exp(-expected), 1e-3);
      const double mav_density =
          p_detect * std::exp(-0.5 * nis) / std::sqrt(std::pow(2.0 * std::numbers::pi, 3) * S.determinant());
      likelier_mav = mav_density > clutter_density_ * s.integration_s;
    }
    const bool consistent =
        (nis <= config_.nis_gate && likelier_mav) || (status_ == TrackStatus::tracking && ex.points >= s.min_points);
    if (searching && (stale_ || !consistent)) {
      // A fix the motion model cannot explain (or no velocity left): restart the filter on it.
      kf_.initialize(m.t, m.z, Eigen::Vector3d::Zero(), std::sqrt(m.R.trace()), config_.initial_vel_sigma);
      stale_ = false;
      // A restart at the ground may be a few ground returns that passed the ground cut.
      if (is_landed(kf_.state())) ground_state_ = GroundState::captured;
      used = ex.points;
    } else if (consistent && kf_.update(m)) {
      stale_ = false;
      used = ex.points;
    }
    if (used > 0) {
      // A lost track found again is judged on its own states, not on the path that led to it;
      // the run of rejections goes on (a false track hopping between walls is still one).
      if (searching) history_.clear();
      last_measurement_t_ = std::max(last_measurement_t_, m.t);
      status_ = TrackStatus::tracking;
      const KalmanState post = kf_.predict(last_measurement_t_);
      fix_gate_ =
          config_.gate_sigma * std::sqrt(post.P.topLeftCorner<3, 3>().trace()) + half_diag + config_.gate_margin;
      density_.observe(distance, s.integration_s, pred.v().norm(), ex.points);
    }
  }
  // A MAV resting on the ground stays where it is until it takes off, when its returns rise out
  // of the band: its velocity is measured as zero. Otherwise the velocity prior (or a slide
  // from returns that blend it with the ground behind it) moves a MAV parked far away, whose
  // returns come one every few frames, and its growing uncertainty declares it lost.
  // Only for a track that reached the ground slowly (or started there), as a MAV touches down: a
  // track that dives onto ground returns (a coasting gate that caught noise returns of the
  // ground near the sensor) or restarts on them would otherwise be held there for good. And only
  // for a track that claims a position (not the lost search).
  const KalmanState now = kf_.predict(to);
  if (!is_landed(now))
    ground_state_ = GroundState::airborne;
  else if (ground_state_ == GroundState::airborne)
    ground_state_ = now.v().norm() <= kTouchdownSpeed ? GroundState::resting : GroundState::captured;
  landed_ = status_ != TrackStatus::lost && ground_state_ == GroundState::resting;
  if (landed_) {
    Measurement rest;
    rest.t = to;
    rest.velocity = true;
    rest.R = kLandedVelocitySigma * kLandedVelocitySigma * Eigen::Matrix3d::Identity();
    kf_.update(rest);
  }
  update_status(to);

  Estimate e = estimate_of(to, kf_.predict(to), status_, s.id);
  e.points = used;
  e.integration_s = s.integration_s;
  const double state_factor = status_ == TrackStatus::tracking ? 1.0 : status_ == TrackStatus::coasting ? 0.5 : 0.0;
  e.confidence = track_confidence_ * state_factor;
  e.failed_validations = failed_validations_;
  estimates_.push_back(e);

  if (status_ != TrackStatus::lost) {
    history_.push_back({to, e.p, e.v});
    yaw_rate_ = fov_.command(to, e.p, e.v, robot_yaw(to));
  } else {
    yaw_rate_ = 0.0;
  }

  if (!plane_) {
    const double d = distance;
    ground_.update(to, kGroundWindowS, point_sigma(d) * 0.5);
  }
  plan_next(s);
  refresh_reference(to);
  trim_buffer(to);
}

void Tracker::run_validation(TimeNs t_end) {
  lf_next_ = t_end + s_to_ns(config_.lf_period_s);
  const TimeNs from = t_end - s_to_ns(config_.lf_window_s);
  auto first = std::partition_point(history_.begin(), history_.end(), [&](const StateSample& s) { return s.t < from; });
  auto last = std::partition_point(first, history_.end(), [&](const StateSample& s) { return s.t < t_end; });
  const std::span<const StateSample> states(&*history_.begin() + (first - history_.begin()),
                                            static_cast<std::size_t>(last - first));
  if (static_cast<int>(states.size()) < config_.validator.min_states) return;
  const ValidationResult r = validator_.validate(states, window(from, t_end), config_.sensor_pose.position);
  validations_.push_back(r);
  track_confidence_ = std::clamp(track_confidence_ + (r.valid ? kConfidenceStep : -kConfidenceStep), 0.0, 1.0);
  if (r.valid) {
    failed_validations_ = 0;
    return;
  }
  if (!r.oversized) return;
  if (failed_validations_++ == 0) failing_since_ = r.t_begin;
  if (config_.validator.demote_after > 0 && failed_validations_ >= config_.validator.demote_after &&
      status_ != TrackStatus::lost)
    demote(t_end);
}

void Tracker::demote(TimeNs t) {
  const KalmanState at = kf_.predict(t);
  demotions_.push_back({t, failing_since_, failed_validations_, at.p()});
  // The demoted track's last estimate, lost: the outputs show where it ended.
  Estimate e = estimate_of(t, at, TrackStatus::lost, StreamId::lf);
  e.failed_validations = failed_validations_;
  estimates_.push_back(e);
  // Searched for as at an automatic start; what the false track sat on becomes background once
  // no prediction keeps it from being learned.
  acquirer_.clear();
  clear_windows(t);
  acquiring_ = true;
  status_ = TrackStatus::lost;
  yaw_rate_ = 0;
  failed_validations_ = 0;
  acq_start_ = t;
  acq_next_ = t + std::max<TimeNs>(s_to_ns(config_.acquisition.window_s), 1);
}

std::vector<Estimate> Tracker::smoothed(std::vector<Estimate> estimates) const {
  std::vector<std::size_t> order(estimates.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return estimates[a].t < estimates[b].t; });
  std::vector<TimeNs> times;
  times.reserve(order.size());
  for (std::size_t i : order) times.push_back(estimates[i].t);
  const std::vector<std::optional<SmoothedState>> states = smooth(kf_.log(), times, config_.accel_psd);
  for (std::size_t k = 0; k < order.size(); ++k) {
    // Without a state (before the first start, or no log kept) the online estimate stays, as it
    // does where the backward pass met a singular covariance.
    if (!states[k] || !states[k]->state.x.allFinite() || !states[k]->state.P.allFinite()) continue;
    const KalmanState& s = states[k]->state;
    Estimate& e = estimates[order[k]];
    e.p = s.p();
    e.v = s.v();
    e.cov_p = s.P.topLeftCorner<3, 3>();
    e.sigma = largest_sigma(e.cov_p);
    // The lost rule of the online track (update_status) with the smoothed uncertainty and the
    // manoeuvre allowance of the nearer measurement, before or after: the smoothed state knows
    // both. A lost stretch the smoother pins from both sides is coasting, no longer lost.
    const double near = std::min(states[k]->since_s, states[k]->until_s);
    const double man = manoeuvre(near) / config_.gate_sigma;
    const double sigma = std::sqrt(s.P.topLeftCorner<3, 3>().trace() / 3.0 + man * man);
    if (e.status == TrackStatus::lost && sigma <= config_.lost_pos_sigma && near <= lost_after_s())
      e.status = TrackStatus::coasting;
  }
  return estimates;
}

}  // namespace mavtrack
