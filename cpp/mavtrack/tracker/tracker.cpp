#include "mavtrack/tracker/tracker.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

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

// The slice of the fixed time grid that holds t (saturated at the ends of the time range, where
// only corrupt times lie).
TimeNs grid_cell(TimeNs t) {
  constexpr TimeNs kMin = std::numeric_limits<TimeNs>::min();
  return t < kMin + kMaxSliceNs ? kMin : kMaxSliceNs * (t / kMaxSliceNs - (t % kMaxSliceNs < 0 ? 1 : 0));
}
}  // namespace

Tracker::Tracker(TrackerConfig config)
    : config_(std::move(config)),
      noise_(sensor_spec(config_.sensor), config_.range_noise),
      density_(sensor_spec(config_.sensor), config_.target_size, config_.target_reflectivity, config_.target_fill),
      policy_(config_, density_),
      extractor_(config_),
      measurement_(config_, noise_, density_),
      streams_(config_, policy_),
      track_(config_),
      kf_(config_.accel_psd, config_.fixed_lag_s),
      validator_(config_.validator, density_),
      fov_(config_.fov, sensor_spec(config_.sensor), config_.sensor_pose),
      prefilter_(config_, noise_),
      acquirer_(config_.acquisition, config_.target_size, config_.max_speed, config_.max_accel, noise_) {
  if (config_.ground_z) {
    plane_.emplace();
    plane_->height = *config_.ground_z;
  }
  history_.reserve(1024);
}

// --- starts -------------------------------------------------------------------------------------

void Tracker::initialize(TimeNs t, const Eigen::Vector3d& p_world, const Eigen::Vector3d& v) {
  prefilter_.background().clear();
  acquiring_ = false;
  lock_t_.reset();
  start_track(t, p_world, v);
  begin_ground_survey(t, p_world);
}

void Tracker::start_search(TimeNs t) {
  prefilter_.background().clear();
  lock_t_.reset();
  begin_search(t);
  begin_ground_survey(t, std::nullopt);
}

void Tracker::begin_search(TimeNs t) {
  acquirer_.clear();
  clear_windows(t);
  acquiring_ = true;
  track_.lose();
  yaw_rate_ = 0;
  acq_start_ = t;
  acq_next_ = t + std::max<TimeNs>(s_to_ns(config_.acquisition.window_s), 1);
}

void Tracker::clear_windows(TimeNs t) {
  window_.clear();
  history_.clear();
  prefilter_.local_ground().clear();
  fov_.reset();
  streams_.clear();
  prefilter_.reset_clock(t);
}

void Tracker::start_track(TimeNs t, const Eigen::Vector3d& p_world, const Eigen::Vector3d& v) {
  kf_.initialize(t, p_world, v, config_.initial_pos_sigma, config_.initial_vel_sigma);
  track_.start(t, config_.gate_sigma * std::sqrt(3.0) * config_.initial_pos_sigma + 0.5 * config_.target_size.norm() +
                      config_.gate_margin);
  track_confidence_ = 0.5;
  failed_validations_ = 0;
  clear_windows(t);
  streams_.start(t);
  for (Stream& s : streams_.all()) plan(s);
  refresh_reference(t);
  // The given state is the track's first estimate.
  Estimate e = estimate_of(t, kf_.state(), track_.status(), streams_.all().front().id);
  e.p = p_world;
  e.v = v;
  e.confidence = track_confidence_;
  estimates_.push_back(e);
}

// --- the ground survey --------------------------------------------------------------------------

void Tracker::begin_ground_survey(TimeNs t, const std::optional<Eigen::Vector3d>& mav) {
  if (plane_ || config_.ground_survey_s <= 0) return;
  survey_mav_ = mav;
  if (survey_) return;  // a restart within the survey: it goes on, with the points it holds
  survey_.emplace(GroundSurveyConfig{}, config_.sensor_pose.position, noise_.range_sigma, noise_.angular_sigma);
  survey_end_ = t + s_to_ns(config_.ground_survey_s);
  held_.clear();
}

void Tracker::survey(std::span<const Point> chunk) {
  // Every point is held (and processed once the plane is known), those of the static scene are
  // surveyed. The MAV's own returns near a known start are left out.
  const double excl = 0.5 * config_.target_size.norm() + config_.background.exclusion;
  const float blind2 = static_cast<float>(noise_.min_range * noise_.min_range);
  for (std::size_t i = 0; i < chunk.size(); ++i) {
    const Point& pt = chunk[i];
    if (pt.t >= survey_end_) {
      end_ground_survey();
      return process_now(chunk.subspan(i));
    }
    held_.push_back(pt);
    if (!pt.xyz.allFinite() || pt.is_no_return() || pt.xyz.squaredNorm() < blind2) continue;
    const Eigen::Vector3d pw = prefilter_.rotation_at(pt.t) * pt.xyz.cast<double>() + config_.sensor_pose.position;
    if (survey_mav_ && (pw - *survey_mav_).norm() < excl) continue;
    survey_->add(pw.cast<float>());
  }
}

void Tracker::end_ground_survey() {
  plane_ = survey_->estimate();
  survey_.reset();
  std::vector<Point> held;
  held.swap(held_);
  process_now(held);
}

// --- points and events --------------------------------------------------------------------------

void Tracker::process(std::span<const Point> chunk) {
  if (!initialized()) return;
  if (survey_) return survey(chunk);
  process_now(chunk);
}

void Tracker::process_now(std::span<const Point> chunk) {
  std::size_t i = 0;
  const std::size_t n = chunk.size();
  while (i < n) {
    // Every frame whose window ends at or before this point is complete.
    run_events_until(chunk[i].t);
    // Slices lie on a fixed time grid, cut at the events: what a point meets depends on its time
    // alone, never on how the stream was cut into chunks.
    const TimeNs cell = grid_cell(chunk[i].t);
    constexpr TimeNs kMax = std::numeric_limits<TimeNs>::max();
    const TimeNs stop = std::min(next_event(), cell > kMax - kMaxSliceNs ? kMax : cell + kMaxSliceNs);
    const auto first = chunk.begin() + static_cast<std::ptrdiff_t>(i);
    const auto last = std::partition_point(first, chunk.end(), [&](const Point& p) { return p.t < stop; });
    const auto j = std::max<std::size_t>(static_cast<std::size_t>(last - chunk.begin()), i + 1);
    if (acquiring_)
      prefilter_.insert_search(chunk.subspan(i, j - i), cell, stop - 1,
                               acq_start_ + s_to_ns(config_.background.min_static_s), plane_, window_);
    else
      prefilter_.insert(chunk.subspan(i, j - i), cell, stop - 1, plane_, window_);
    i = j;
  }
}

void Tracker::finish() {
  if (!initialized()) return;
  if (survey_) end_ground_survey();
  if (!prefilter_.any()) return;
  run_events_until(prefilter_.clock() + 1);
}

TimeNs Tracker::next_event() const { return acquiring_ ? acq_next_ : streams_.next_event(); }

void Tracker::run_events_until(TimeNs t) {
  while (next_event() <= t) {
    const TimeNs e = next_event();
    if (acquiring_)
      run_acquisition(e);
    else if (Stream* s = streams_.due(e))
      run_frame(*s);
    else
      run_validation(e);
  }
}

void Tracker::run_acquisition(TimeNs t_end) {
  const TimeNs window_ns = std::max<TimeNs>(s_to_ns(config_.acquisition.window_s), 1);
  acq_next_ = t_end + window_ns;
  const std::optional<AcquisitionLock> lock =
      acquirer_.step(window_.between(t_end - window_ns, t_end), t_end, config_.sensor_pose.position, density_);
  if (lock) {
    acquiring_ = false;
    if (!lock_t_) lock_t_ = t_end;
    start_track(lock->t, lock->p, lock->v);
    return;
  }
  window_.drop_before(t_end);  // only the current window is ever searched
}

// --- one frame ----------------------------------------------------------------------------------

void Tracker::run_frame(Stream& s) {
  const TimeNs to = s.t_end;
  const TimeNs from = to - s_to_ns(s.integration_s);
  const KalmanState pred = kf_.predict(from + (to - from) / 2);
  const double distance = (pred.p() - config_.sensor_pose.position).norm();
  // The returns of a MAV on the ground may all lie in the ground-noise band (a Tello is 41 mm
  // tall): they count for a track predicted there (up to the band's top, as such returns scatter
  // its centre about the resting band's edge) no faster than a touchdown, and for no other.
  const bool ground_noise_ok = is_landed(pred, 2.0) && pred.v().norm() <= kTouchdownSpeed;
  const Extraction& ex = extract(s, from, to, pred, distance, ground_noise_ok);
  const int used = fuse(s, ex, pred, distance);
  hold_landed(to);
  update_status(to);
  emit(s, to, used);
  if (!plane_) prefilter_.local_ground().update(to, kGroundWindowS, noise_.point_sigma(distance) * 0.5);
  plan(s);
  refresh_reference(to);
  trim(to);
}

const Extraction& Tracker::extract(const Stream& s, TimeNs from, TimeNs to, const KalmanState& pred, double distance,
                                   bool ground_noise_ok) {
  const Eigen::Vector3d origin = config_.sensor_pose.position;
  const std::span<const WorldPoint> pts = window_.between(from, to);
  if (track_.status() == TrackStatus::lost) {
    const Eigen::Vector3d center = above_ground(pred.p());
    ReacquireInput rq = measurement_.search_region(pred, center, ground_height(center), s.integration_s, distance,
                                                   s.min_points, origin, track_);
    rq.accept_ground_noise = ground_noise_ok;
    return extractor_.reacquire(pts, rq);
  }
  ExtractionInput in =
      measurement_.gate(pred, s.integration_s, distance, pred.v().norm(), s.min_points, origin, track_);
  in.accept_ground_noise = ground_noise_ok;
  const Extraction* ex = &extractor_.extract(pts, in);
  // MF is the persistent, accurate stream: a dense frame that still covers only part of a large
  // MAV across the line of sight (the rosette's petals sweep over it) is widened to the longest
  // MF window, which usually covers all of it.
  const double w_min = std::min(config_.target_size.x(), config_.target_size.y());
  const double widest = config_.mf.max_integration_s;
  if (s.id == StreamId::mf && config_.mode == TrackerMode::adaptive && ex->found && ex->points >= s.min_points &&
      ex->extent[1] < w_min && s.integration_s < widest) {
    const TimeNs wide_from = to - s_to_ns(widest);
    const KalmanState wide = kf_.predict(wide_from + (to - wide_from) / 2);
    in = measurement_.gate(wide, widest, distance, pred.v().norm(), s.min_points, origin, track_);
    in.accept_ground_noise = ground_noise_ok;
    ex = &extractor_.extract(window_.between(wide_from, to), in);
  }
  measurement_.observe_clutter(ex->rivals, in.gate_radius, s.integration_s);
  return *ex;
}

int Tracker::fuse(const Stream& s, const Extraction& ex, const KalmanState& pred, double distance) {
  // A frame is accepted with any MAV-sized cluster (the extractor's size test) of at least
  // min_cluster_points: the density model may over-predict (a dark MAV, the sparse centre of a
  // Livox pattern), and a rule requiring its count would reject every frame the online
  // calibration needs to correct it.
  if (!ex.found || ex.points < config_.min_cluster_points) return 0;
  const bool searching = track_.status() == TrackStatus::lost;
  const Measurement m = measurement_.measure(ex, distance, s.integration_s, s.min_points, pred);
  const Innovation in = kf_.innovation(m);
  // The innovation test guards single points (one return inside a gate of several sigma may be
  // clutter) and the grown gates of coasting and lost tracks. While tracking, a MAV-sized cluster
  // with the stream's full count in the capped gate is the MAV even when a manoeuvre has made the
  // prediction overconfident; rejecting it would lose the track. A cluster below the stream's
  // count (a few noise returns of the ground or a wall are MAV-sized too) must also be likelier
  // the MAV than clutter.
  const bool likelier_mav = searching || ex.points >= s.min_points ||
                            measurement_.likelier_mav(in, distance, s.integration_s, pred.v().norm());
  const bool consistent = (in.nis <= config_.nis_gate && likelier_mav) ||
                          (track_.status() == TrackStatus::tracking && ex.points >= s.min_points);
  int used = 0;
  if (searching && (track_.stale() || !consistent)) {
    // A fix the motion model cannot explain (or no velocity left): restart the filter on it.
    kf_.initialize(m.t, m.z, Eigen::Vector3d::Zero(), std::sqrt(m.R.trace()), config_.initial_vel_sigma);
    track_.set_stale(false);
    // A restart at the ground may be a few ground returns that passed the ground cut.
    if (is_landed(kf_.state())) track_.set_captured();
    used = ex.points;
  } else if (consistent && kf_.update(m)) {
    track_.set_stale(false);
    used = ex.points;
  }
  if (used == 0) return 0;
  // A lost track found again is judged on its own states, not on the path that led to it; the
  // run of rejections goes on (a false track hopping between walls is still one).
  if (searching) history_.clear();
  const KalmanState post = kf_.predict(std::max(track_.last_fix(), m.t));
  track_.fixed(m.t, config_.gate_sigma * std::sqrt(post.P.topLeftCorner<3, 3>().trace()) +
                        0.5 * config_.target_size.norm() + config_.gate_margin);
  density_.observe(distance, s.integration_s, pred.v().norm(), ex.points);
  return used;
}

void Tracker::hold_landed(TimeNs t) {
  // A MAV resting on the ground stays where it is until it takes off, when its returns rise out
  // of the band: its velocity is measured as zero. Otherwise the velocity prior (or a slide from
  // returns that blend it with the ground behind it) moves a MAV parked far away, whose returns
  // come one every few frames, and its growing uncertainty declares it lost.
  const KalmanState now = kf_.predict(t);
  if (!track_.update_ground(is_landed(now), now.v().norm())) return;
  Measurement rest;
  rest.t = t;
  rest.velocity = true;
  rest.R = kLandedVelocitySigma * kLandedVelocitySigma * Eigen::Matrix3d::Identity();
  kf_.update(rest);
}

void Tracker::update_status(TimeNs t) {
  const KalmanState pred = kf_.predict(t);
  const TrackStatus next = track_.next_status(t, pred);
  if (next == TrackStatus::lost && track_.status() != TrackStatus::lost) fov_.reset();
  if (track_.needs_stale_restart(next, t)) {
    // The search centre stops where the prediction is, keeping the position uncertainty it has
    // grown to (restarting it small would shrink the search region around a stale position).
    kf_.initialize(t, above_ground(pred.p()), Eigen::Vector3d::Zero(), largest_sigma(pred.P.topLeftCorner<3, 3>()),
                   config_.initial_vel_sigma);
    track_.set_stale(true);
  }
  track_.set_status(next);
}

void Tracker::emit(const Stream& s, TimeNs t, int used) {
  const TrackStatus status = track_.status();
  Estimate e = estimate_of(t, kf_.predict(t), status, s.id);
  e.points = used;
  e.integration_s = s.integration_s;
  const double state_factor = status == TrackStatus::tracking ? 1.0 : status == TrackStatus::coasting ? 0.5 : 0.0;
  e.confidence = track_confidence_ * state_factor;
  e.failed_validations = failed_validations_;
  estimates_.push_back(e);
  if (status == TrackStatus::lost) {
    yaw_rate_ = 0.0;
    return;
  }
  history_.push_back({t, e.p, e.v});
  yaw_rate_ = fov_.command(t, e.p, e.v, prefilter_.odometry().yaw(t));
}

void Tracker::plan(Stream& s) {
  const KalmanState pred = kf_.predict(s.t_end);
  decisions_.push_back(streams_.plan(s, (pred.p() - config_.sensor_pose.position).norm(), pred.v().norm()));
}

void Tracker::refresh_reference(TimeNs t) {
  const KalmanState pred = kf_.predict(t);
  PrefilterRegion r = prefilter_.region();  // the ground margin stays where no ground is known
  r.t = t;
  r.p = above_ground(pred.p());
  r.v = pred.v();
  // The union of the streams' regions: the widest gate plus the validator's corridor.
  const double longest = streams_.longest_integration();
  r.radius = measurement_.gate_radius(pred, longest, track_) + config_.validator.corridor_margin;
  // The search region of a lost track grows (up to max_speed): the static scene must be learned
  // wherever the region will reach within min_static_s, or the region reaches a crate or a column
  // before it is background and the parts of it a frame covers are MAV-sized.
  r.learn_lead = config_.background.learn_margin;
  if (track_.status() == TrackStatus::lost) {
    const KalmanState ahead = kf_.predict(t + s_to_ns(config_.background.min_static_s));
    r.learn_lead =
        std::max(r.learn_lead, measurement_.gate_radius(ahead, longest, track_) -
                                   measurement_.gate_radius(pred, longest, track_) + (ahead.p() - pred.p()).norm());
  }
  const double d = (r.p - config_.sensor_pose.position).norm();
  // The annulus must exclude the MAV even when the prediction is off by a few sigma.
  const double sp = std::sqrt(pred.P.topLeftCorner<3, 3>().trace());
  r.annulus_inner = 0.5 * config_.target_size.norm() + 3.0 * (noise_.point_sigma(d) + sp) + 0.05;
  // The ground cut's margin for ground points under the MAV.
  if (auto g = ground_height(r.p)) {
    const Eigen::Vector3d ray = Eigen::Vector3d(r.p.x(), r.p.y(), *g) - config_.sensor_pose.position;
    r.ground_margin = prefilter_.ground_margin_at(ray.norm(), std::abs(ray.z()));
  }
  prefilter_.set_region(r);
}

void Tracker::trim(TimeNs t) {
  window_.drop_before(t - s_to_ns(std::max(config_.lf_window_s, streams_.longest_integration()) + 0.05));
  const TimeNs keep_states = t - s_to_ns(config_.lf_window_s + 0.5);
  std::size_t drop = 0;
  while (drop < history_.size() && history_[drop].t < keep_states) ++drop;
  if (drop > 64) history_.erase(history_.begin(), history_.begin() + static_cast<std::ptrdiff_t>(drop));
}

bool Tracker::is_landed(const KalmanState& s, double margins) const {
  return on_ground(s.p().z(), ground_height(s.p()), 0.5 * config_.target_size.z(),
                   margins * prefilter_.region().ground_margin);
}

Eigen::Vector3d Tracker::above_ground(Eigen::Vector3d p) const {
  // A prediction coasting downwards must not take the search below the ground, where the ground
  // cut would no longer apply and ground points would be searched for the MAV.
  if (const auto g = ground_height(p)) p.z() = std::max(p.z(), *g + 0.5 * config_.target_size.z());
  return p;
}

// --- validation ---------------------------------------------------------------------------------

void Tracker::run_validation(TimeNs t_end) {
  streams_.validated(t_end);
  const TimeNs from = t_end - s_to_ns(config_.lf_window_s);
  auto first = std::partition_point(history_.begin(), history_.end(), [&](const StateSample& s) { return s.t < from; });
  auto last = std::partition_point(first, history_.end(), [&](const StateSample& s) { return s.t < t_end; });
  const std::span<const StateSample> states(&*history_.begin() + (first - history_.begin()),
                                            static_cast<std::size_t>(last - first));
  if (static_cast<int>(states.size()) < config_.validator.min_states) return;
  const ValidationResult r = validator_.validate(states, window_.between(from, t_end), config_.sensor_pose.position);
  validations_.push_back(r);
  track_confidence_ = std::clamp(track_confidence_ + (r.valid ? kConfidenceStep : -kConfidenceStep), 0.0, 1.0);
  if (r.valid) {
    failed_validations_ = 0;
    return;
  }
  if (!r.oversized) return;
  if (failed_validations_++ == 0) failing_since_ = r.t_begin;
  if (config_.validator.demote_after > 0 && failed_validations_ >= config_.validator.demote_after &&
      track_.status() != TrackStatus::lost)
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
  failed_validations_ = 0;
  begin_search(t);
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
    // The lost rule of the online track (TrackState::next_status) with the smoothed uncertainty
    // and the manoeuvre allowance of the nearer measurement, before or after: the smoothed state
    // knows both. A lost stretch the smoother pins from both sides is coasting, no longer lost.
    const double near = std::min(states[k]->since_s, states[k]->until_s);
    const double man = manoeuvre(config_.max_accel, near) / config_.gate_sigma;
    const double sigma = std::sqrt(s.P.topLeftCorner<3, 3>().trace() / 3.0 + man * man);
    if (e.status == TrackStatus::lost && sigma <= config_.lost_pos_sigma && near <= track_.lost_after_s())
      e.status = TrackStatus::coasting;
  }
  return estimates;
}

}  // namespace mavtrack
