#include "mavtrack/tracker/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mavtrack/core/error.hpp"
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

// The slice of the fixed time grid that holds t (saturated at the ends of the time range, where
// only corrupt times lie).
TimeNs grid_cell(TimeNs t) {
  constexpr TimeNs kMin = std::numeric_limits<TimeNs>::min();
  return t < kMin + kMaxSliceNs ? kMin : kMaxSliceNs * (t / kMaxSliceNs - (t % kMaxSliceNs < 0 ? 1 : 0));
}
}  // namespace

Tracker::Tracker(TrackerConfig config)
    : config_(std::move(config)),
      noise_(sensor_spec(config_.sensor.model), config_.sensor.range_noise),
      density_(sensor_spec(config_.sensor.model), config_.target.size, config_.target.reflectivity,
               config_.target.fill),
      policy_(config_.streams, config_.target.size, density_),
      extractor_(config_.extraction, config_.target.size, config_.acquisition.max_count_ratio),
      measurement_(config_, noise_, density_),
      streams_(config_, policy_),
      track_(config_.track, config_.extraction.gate_sigma, config_.mode, config_.fixed_hz),
      kf_(config_.fusion.accel_psd, config_.fusion.fixed_lag_s),
      lf_(config_, density_),
      fov_(config_.fov, sensor_spec(config_.sensor.model), config_.sensor.pose),
      prefilter_(config_, noise_),
      acquirer_(config_.acquisition, config_.target.size, config_.track.max_speed, config_.track.max_accel, noise_) {
  if (const std::vector<ConfigViolation> bad = validate(config_); !bad.empty())
    throw InputError("tracker configuration: " + describe(bad));
  if (config_.sensor.ground_z) {
    plane_.emplace();
    plane_->height = *config_.sensor.ground_z;
  }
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
  lf_.clear_states();
  prefilter_.local_ground().clear();
  fov_.reset();
  streams_.clear();
  prefilter_.reset_clock(t);
}

void Tracker::start_track(TimeNs t, const Eigen::Vector3d& p_world, const Eigen::Vector3d& v) {
  kf_.initialize(t, p_world, v, config_.fusion.initial_pos_sigma, config_.fusion.initial_vel_sigma);
  track_.start(t, config_.extraction.gate_sigma * std::sqrt(3.0) * config_.fusion.initial_pos_sigma +
                      0.5 * config_.target.size.norm() + config_.extraction.gate_margin);
  lf_.start();
  clear_windows(t);
  streams_.start(t);
  for (Stream& s : streams_.all()) plan(s);
  refresh_reference(t);
  // The given state is the track's first estimate.
  Estimate e = estimate_of(t, kf_.state(), track_.status(), streams_.all().front().id);
  e.p = p_world;
  e.v = v;
  e.confidence = lf_.confidence();
  estimates_.push_back(e);
}

// --- the ground survey --------------------------------------------------------------------------

void Tracker::begin_ground_survey(TimeNs t, const std::optional<Eigen::Vector3d>& mav) {
  if (plane_ || config_.sensor.ground_survey_s <= 0) return;
  survey_.begin(t, config_.sensor.ground_survey_s, mav, config_.sensor.pose.position, noise_.range_sigma,
                noise_.angular_sigma, 0.5 * config_.target.size.norm() + config_.background.exclusion,
                noise_.min_range);
}

void Tracker::end_ground_survey() {
  std::vector<Point> held;
  plane_ = survey_.end(held);
  process_now(held);
}

// --- points and events --------------------------------------------------------------------------

void Tracker::process(std::span<const Point> chunk) {
  if (!initialized()) return;
  if (survey_.active()) {
    const std::size_t held =
        survey_.hold(chunk, [&](TimeNs t) -> const Eigen::Matrix3d& { return prefilter_.rotation_at(t); });
    if (held == chunk.size()) return;
    end_ground_survey();
    chunk = chunk.subspan(held);
  }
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
  if (survey_.active()) end_ground_survey();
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
      acquirer_.step(window_.between(t_end - window_ns, t_end), t_end, config_.sensor.pose.position, density_);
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
  const double distance = (pred.p() - config_.sensor.pose.position).norm();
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
  const Eigen::Vector3d origin = config_.sensor.pose.position;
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
  const double w_min = std::min(config_.target.size.x(), config_.target.size.y());
  const double widest = config_.streams.mf.max_integration_s;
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
  if (!ex.found || ex.points < config_.extraction.min_cluster_points) return 0;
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
  const bool consistent = (in.nis <= config_.extraction.nis_gate && likelier_mav) ||
                          (track_.status() == TrackStatus::tracking && ex.points >= s.min_points);
  int used = 0;
  if (searching && (track_.stale() || !consistent)) {
    // A fix the motion model cannot explain (or no velocity left): restart the filter on it.
    kf_.initialize(m.t, m.z, Eigen::Vector3d::Zero(), std::sqrt(m.R.trace()), config_.fusion.initial_vel_sigma);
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
  if (searching) lf_.clear_states();
  const KalmanState post = kf_.predict(std::max(track_.last_fix(), m.t));
  track_.fixed(m.t, config_.extraction.gate_sigma * std::sqrt(post.P.topLeftCorner<3, 3>().trace()) +
                        0.5 * config_.target.size.norm() + config_.extraction.gate_margin);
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
                   config_.fusion.initial_vel_sigma);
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
  e.confidence = lf_.confidence() * state_factor;
  e.failed_validations = lf_.failed();
  estimates_.push_back(e);
  if (status == TrackStatus::lost) {
    yaw_rate_ = 0.0;
    return;
  }
  lf_.record({t, e.p, e.v});
  yaw_rate_ = fov_.command(t, e.p, e.v, prefilter_.odometry().yaw(t));
}

void Tracker::plan(Stream& s) {
  const KalmanState pred = kf_.predict(s.t_end);
  decisions_.push_back(streams_.plan(s, (pred.p() - config_.sensor.pose.position).norm(), pred.v().norm()));
}

void Tracker::refresh_reference(TimeNs t) {
  const KalmanState pred = kf_.predict(t);
  // The union of the streams' regions: the widest gate plus the validator's corridor.
  const double longest = streams_.longest_integration();
  const double gate = measurement_.gate_radius(pred, longest, track_);
  // The search region of a lost track grows (up to max_speed): the static scene must be learned
  // wherever the region will reach within min_static_s, or the region reaches a crate or a column
  // before it is background and the parts of it a frame covers are MAV-sized.
  double lead = config_.background.learn_margin;
  if (track_.status() == TrackStatus::lost) {
    const KalmanState ahead = kf_.predict(t + s_to_ns(config_.background.min_static_s));
    lead = std::max(lead, measurement_.gate_radius(ahead, longest, track_) - gate + (ahead.p() - pred.p()).norm());
  }
  prefilter_.follow(pred, above_ground(pred.p()), gate + config_.validator.corridor_margin, lead, plane_);
}

void Tracker::trim(TimeNs t) {
  window_.drop_before(t - s_to_ns(std::max(config_.streams.lf_window_s, streams_.longest_integration()) + 0.05));
  lf_.trim(t);
}

bool Tracker::is_landed(const KalmanState& s, double margins) const {
  return on_ground(s.p().z(), ground_height(s.p()), 0.5 * config_.target.size.z(),
                   margins * prefilter_.region().ground_margin);
}

Eigen::Vector3d Tracker::above_ground(Eigen::Vector3d p) const {
  // A prediction coasting downwards must not take the search below the ground, where the ground
  // cut would no longer apply and ground points would be searched for the MAV.
  if (const auto g = ground_height(p)) p.z() = std::max(p.z(), *g + 0.5 * config_.target.size.z());
  return p;
}

// --- validation ---------------------------------------------------------------------------------

void Tracker::run_validation(TimeNs t_end) {
  streams_.validated(t_end);
  const auto r = lf_.validate(t_end, window_.between(t_end - s_to_ns(config_.streams.lf_window_s), t_end),
                              config_.sensor.pose.position);
  if (!r) return;
  validations_.push_back(*r);
  if (r->oversized && lf_.demote_now() && track_.status() != TrackStatus::lost) demote(t_end);
}

void Tracker::demote(TimeNs t) {
  const KalmanState at = kf_.predict(t);
  demotions_.push_back({t, lf_.failing_since(), lf_.failed(), at.p()});
  // The demoted track's last estimate, lost: the outputs show where it ended.
  Estimate e = estimate_of(t, at, TrackStatus::lost, StreamId::lf);
  e.failed_validations = lf_.failed();
  estimates_.push_back(e);
  // Searched for as at an automatic start; what the false track sat on becomes background once
  // no prediction keeps it from being learned.
  lf_.reset_rejections();
  begin_search(t);
}

std::vector<Estimate> Tracker::smoothed(std::vector<Estimate> estimates) const {
  return smooth_estimates(kf_.log(), std::move(estimates), config_.fusion.accel_psd, track_);
}

}  // namespace mavtrack
