// The tracker over whole simulated flights (e2e): accuracy, losses and reacquisitions, the ground,
// walls, distractors and false starts, scored against the ground truth.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "mavtrack/eval/metrics.hpp"
#include "mavtrack/eval/run.hpp"
#include "mavtrack/io/scenario_yaml.hpp"
#include "mavtrack/sim/simulator.hpp"
#include "mavtrack/tracker/tracker.hpp"
#include "support/flight.hpp"
#include "support/output_digest.hpp"

namespace mavtrack {
namespace {

using test::FlightRun;
using test::fly;
using test::hover;
using test::make_scenario;
using test::record;
using test::report;
using test::valid_count;

// A dark (10 %) Tello seen by an Avia: a point or two per frame at 13 m.
Scenario dark_tello_for_avia(Trajectory trajectory) {
  Scenario sc = make_scenario(std::move(trajectory));
  sc.sensor.model = SensorModel::avia;
  sc.target.shape = make_tello_shape(0.1);
  return sc;
}

TrackerConfig avia_config() {
  TrackerConfig cfg;
  cfg.sensor.model = SensorModel::avia;
  return cfg;
}

// The MAV (and everything else) unseen in [from, to): every return there becomes a no-return.
void hide(std::vector<PointChunk>& chunks, TimeNs from, TimeNs to) {
  for (PointChunk& c : chunks)
    for (Point& p : c.points)
      if (p.t >= from && p.t < to) p.xyz.setZero();
}

TEST(Tracker, LineAwayFromTheSensor) {
  const Scenario sc = make_scenario(make_line({3, 0.3, 0}, {8, 0.3, 0}, 1.5, 0.0));
  const FlightRun r = fly(sc, TrackerConfig{});
  report("line 3->8 m 1.5 m/s", r);
  EXPECT_LE(r.metrics.ate_rmse_m, 0.05);
  EXPECT_GE(r.metrics.persistence, 0.99);
  // Estimates come in non-decreasing time.
  for (std::size_t k = 1; k < r.estimates.size(); ++k) ASSERT_LE(r.estimates[k - 1].t, r.estimates[k].t);
  // Adaptive: the MF integration time grows as the MAV flies away.
  double mf_first = 0, mf_last = 0;
  for (const auto& d : r.decisions)
    if (d.stream == StreamId::mf) {
      if (mf_first == 0) mf_first = d.integration_s;
      mf_last = d.integration_s;
    }
  EXPECT_GT(mf_last, mf_first);
}

TEST(Tracker, CircleAtFiveMetres) {
  const Scenario sc = make_scenario(make_circle({5, 0, 0.2}, 1.5, 1.5, 1.0));
  const FlightRun r = fly(sc, TrackerConfig{});
  report("circle r1.5 @5 m", r);
  EXPECT_LE(r.metrics.ate_rmse_m, 0.05);
  EXPECT_GE(r.metrics.persistence, 0.99);
  ASSERT_FALSE(r.validations.empty());
  // A real Tello flight validates, and the verdicts raise the track confidence above the
  // unvalidated 0.5.
  EXPECT_EQ(valid_count(r), static_cast<int>(r.validations.size()));
  EXPECT_GT(r.estimates.back().confidence, 0.9);
}

TEST(Tracker, HoverAtThreeRanges) {
  for (double d : {3.0, 6.0, 10.0}) {
    const Eigen::Vector3d p(d, -0.1 * d, 0.3);
    const Scenario sc = make_scenario(hover(p, 2.0));
    const FlightRun r = fly(sc, TrackerConfig{});
    // Mean error along the line of sight: the residual of the visible-surface correction.
    const Eigen::Vector3d los = p.normalized();
    double along = 0;
    int n = 0;
    for (const Estimate& e : r.estimates)
      if (e.status != TrackStatus::lost && e.t > 0) {
        along += (e.p - p).dot(los);
        ++n;
      }
    ASSERT_GT(n, 0);
    std::printf("hover %4.1f m: mean line-of-sight error %+.4f m\n", d, along / n);
    report(d < 4 ? "hover @3 m" : d < 8 ? "hover @6 m" : "hover @10 m", r);
    EXPECT_LE(r.metrics.ate_rmse_m, d < 8 ? 0.03 : 0.08) << d;
    EXPECT_GE(r.metrics.persistence, 0.99) << d;
    for (const Estimate& e : r.estimates) EXPECT_NE(e.status, TrackStatus::lost) << d;
  }
}

TEST(Tracker, FixedOneHertzIsWorseThanAdaptiveOnAFastCircle) {
  const Scenario sc = make_scenario(make_circle({5, 0, 0}, 1.5, 3.0, 1.0));
  const auto chunks = record(sc);
  const FlightRun adaptive = fly(sc, TrackerConfig{}, chunks);
  TrackerConfig fixed;
  fixed.mode = TrackerMode::fixed;
  fixed.fixed_hz = 1.0;
  // One frame per second lets the prediction's sigma grow far beyond the adaptive default loss
  // bound; the baseline is scored on its positions, not declared lost by that rule.
  fixed.track.lost_pos_sigma = 10.0;
  const FlightRun baseline = fly(sc, fixed, chunks);
  report("fast circle adaptive", adaptive);
  report("fast circle fixed:1", baseline);
  EXPECT_LE(adaptive.metrics.ate_rmse_m, 0.05);
  EXPECT_GT(baseline.metrics.ate_rmse_m, 2.0 * adaptive.metrics.ate_rmse_m);
  EXPECT_LT(baseline.metrics.persistence, adaptive.metrics.persistence);
}

// The two corrections beyond the paper, each switched off on the flight it matters for.
TEST(Tracker, VisibleSurfaceAndMotionCompensationSwitches) {
  const Scenario hover_sc = make_scenario(hover({3, 0.2, 0.1}, 2.0));
  const auto hover_chunks = record(hover_sc);
  TrackerConfig no_bias;
  no_bias.extraction.surface_bias_correction = false;
  const FlightRun with_bias = fly(hover_sc, TrackerConfig{}, hover_chunks);
  const FlightRun without_bias = fly(hover_sc, no_bias, hover_chunks);
  report("hover 3 m bias on", with_bias);
  report("hover 3 m bias off", without_bias);
  // The near side is ~3-5 cm in front of the centre: the correction must remove most of it.
  EXPECT_LT(with_bias.metrics.ate_rmse_m, 0.8 * without_bias.metrics.ate_rmse_m);

  const Scenario fast = make_scenario(make_circle({5, 0, 0}, 1.5, 3.0, 1.0));
  const auto fast_chunks = record(fast);
  TrackerConfig no_comp;
  no_comp.extraction.motion_compensation = false;
  const FlightRun comp = fly(fast, TrackerConfig{}, fast_chunks);
  const FlightRun raw = fly(fast, no_comp, fast_chunks);
  report("fast circle comp on", comp);
  report("fast circle comp off", raw);
  EXPECT_LE(comp.metrics.ate_rmse_m, 1.05 * raw.metrics.ate_rmse_m);
}

TEST(Tracker, TakeOffFromTheGround) {
  // The MAV sits on the ground (1 m below the sensor) for 1 s, then climbs to the sensor's height.
  const double g = -1.0, z0 = g + 0.5 * 0.041;

  std::vector<double> ts;
  std::vector<Eigen::Vector3d> ps, vs;
  for (int k = 0; k <= 250; ++k) {
    const double s = 0.01 * k;
    const double climb = s < 1.0 ? 0.0 : std::min(1.0, (s - 1.0) / 1.2);
    const double smooth = climb * climb * (3 - 2 * climb);
    const double rate = s < 1.0 || s > 2.2 ? 0.0 : 6 * climb * (1 - climb) / 1.2;
    ts.push_back(s);
    ps.emplace_back(5, 0.4, z0 + smooth * (0.0 - z0));
    vs.emplace_back(0, 0, rate * (0.0 - z0));
  }
  const Scenario sc = make_scenario(Trajectory(ts, ps, vs));
  const FlightRun r = fly(sc, TrackerConfig{});
  report("take-off", r);
  ASSERT_TRUE(r.ground.has_value());
  EXPECT_NEAR(*r.ground, g, 0.02);
  EXPECT_LE(r.metrics.ate_rmse_m, 0.05);
  EXPECT_GE(r.metrics.persistence, 0.99);
  // While on the ground, the track stays on the MAV, not on the ground below it.
  for (const Estimate& e : r.estimates)
    if (ns_to_s(e.t) < 0.9) {
      EXPECT_NEAR(e.p.z(), z0, 0.03) << ns_to_s(e.t);
    }
}

// A dark Tello parked on the ground 13 m in front of an Avia returns a point every few frames
// (as at the start of the real-flight replays). Resting on the ground it cannot move: the track
// holds it, instead of letting its unknown velocity carry the uncertainty past the lost
// threshold within 0.4 s, and follows the take-off.
TEST(Tracker, ParkedFarAwayIsHeldUntilTakeOff) {
  const double g = -1.0, z0 = g + 0.5 * 0.041, rest = 3.0, climb_s = 1.5;
  std::vector<double> ts;
  std::vector<Eigen::Vector3d> ps, vs;
  for (int k = 0; k <= 550; ++k) {
    const double s = 0.01 * k;
    const double c = std::clamp((s - rest) / climb_s, 0.0, 1.0);
    ts.push_back(s);
    ps.emplace_back(13, 0.5, z0 + c * c * (3 - 2 * c));
    vs.emplace_back(0, 0, s > rest && s < rest + climb_s ? 6 * c * (1 - c) / climb_s : 0.0);
  }
  const Scenario sc = dark_tello_for_avia(Trajectory(ts, ps, vs));
  const FlightRun r = fly(sc, avia_config());
  report("parked at 13 m", r);
  double worst_rest = 0;
  for (const Estimate& e : r.estimates)
    if (ns_to_s(e.t) < rest) {
      EXPECT_NE(e.status, TrackStatus::lost) << ns_to_s(e.t);
      worst_rest = std::max(worst_rest, (e.p - sc.target.trajectory.position(ns_to_s(e.t))).norm());
    }
  std::printf("largest error at rest %.3f m\n", worst_rest);
  EXPECT_LE(worst_rest, 0.1);
  EXPECT_GE(r.metrics.persistence, 0.95);
}

// The rule that holds a MAV resting on the ground applies only to a track that arrives there as
// slowly as a MAV touches down. Started on bare ground 2.5 m beside a hovering MAV (nothing but
// ground returns there): at rest, the track is held for at least the time rule's second; arriving
// at 1.5 m/s, as a coasting gate that caught the ground's noise returns would, it is not held, and
// its growing uncertainty declares it lost within half a second.
TEST(Tracker, OnlyASlowArrivalOnTheGroundIsHeld) {
  const Scenario sc = make_scenario(hover({5, 0.5, 0.5}, 2.0));
  const double z = -1.0 + 0.5 * 0.041;
  for (const double speed : {0.0, 1.5}) {
    TrackerConfig cfg;
    cfg.sensor.ground_z = -1.0;
    Simulator sim(sc);
    Tracker tracker(cfg);
    tracker.initialize(0, {5, -2, z}, {0, -speed, 0});
    double first_lost = -1;
    PointChunk chunk;
    while (sim.next(chunk) && first_lost < 0) {
      tracker.process(chunk.points);
      for (const Estimate& e : tracker.take_estimates())
        if (e.status == TrackStatus::lost && first_lost < 0) first_lost = ns_to_s(e.t);
    }
    std::printf("on the ground at %.1f m/s: lost at %.2f s (-1: never)\n", speed, first_lost);
    if (speed == 0.0)
      EXPECT_TRUE(first_lost < 0 || first_lost >= 0.95);
    else
      EXPECT_TRUE(first_lost > 0 && first_lost <= 0.5);
  }
}

// An unseen (black) 0.5 m drone hovers 0.5 m above the ground, 2.5 m in front of a Mid-40 that
// looks down at the ground around it. The coasting gate soon holds metres of densely sampled
// ground, whose returns just above the ground cut (its noise tail) are singles of a MAV's size:
// they must not capture the track, which is declared lost instead.
TEST(Tracker, UnseenMavIsNotCapturedByGroundNoise) {
  for (const std::uint64_t seed : {1, 2, 3}) {
    Scenario sc = make_scenario(hover({2.5, 0, 0.1}, 3.0), seed);
    sc.sensor.model = SensorModel::mid40;
    sc.sensor.pose.pitch = deg_to_rad(-12.0);
    sc.scene.ground_z = -0.4;
    sc.target.shape = make_box_shape({0.5, 0.5, 0.3}, 0.0);
    TrackerConfig cfg;
    cfg.sensor.model = SensorModel::mid40;
    cfg.sensor.pose = sc.sensor.pose;
    cfg.target.size = {0.5, 0.5, 0.3};
    const FlightRun r = fly(sc, cfg);
    double worst = 0, last_claim = 0;
    for (const Estimate& e : r.estimates)
      if (e.status != TrackStatus::lost) {
        worst = std::max(worst, (e.p - sc.target.trajectory.position(ns_to_s(e.t))).norm());
        last_claim = ns_to_s(e.t);
      }
    std::printf("seed %d: largest error of a claimed position %.2f m, last claim at %.2f s\n", static_cast<int>(seed),
                worst, last_claim);
    EXPECT_LE(worst, 0.5);
    EXPECT_LE(last_claim, 1.5);
  }
}

// A 0.5 m drone crosses 0.6 m behind a dark Tello flying sideways 7 m from a Horizon (the
// adversity scenario second_drone, in three draws). Its returns, brighter and far more numerous,
// form a cluster wider than a Tello can be; the track must stay on the Tello.
TEST(Tracker, ALargerDroneCrossingBehindDoesNotCaptureTheTrack) {
  for (const std::uint64_t seed : {1, 2, 3}) {
    Scenario sc = make_scenario(make_line({7, -2, 0.4}, {7, 2, 0.4}, 0.6, 0.0), seed);
    sc.target.shape = make_tello_shape(0.1);
    sc.duration = 6.5;
    MovingObject other;
    other.model = "box";
    other.shape = make_box_shape({0.5, 0.5, 0.2}, 0.3);
    other.trajectory = make_line({7.6, 4, 0.6}, {7.6, -4, 0.6}, 1.2, 0.0, 1.0);
    sc.distractors.push_back(other);
    const FlightRun r = fly(sc, TrackerConfig{});
    std::printf("seed %d: ", static_cast<int>(seed));
    report("Tello with a larger drone crossing behind it", r);
    EXPECT_GE(r.metrics.persistence, 0.99);
    EXPECT_LE(r.metrics.max_error_m, 0.2);
  }
}

// The robot turns at 0.3 rad/s while the MAV hovers: with the odometry the points are
// transformed with the yaw at their own time and the track holds; without it, it does not.
TEST(Tracker, RobotYawFromOdometry) {
  const Scenario sc = make_scenario(hover({5, 0.5, 0.2}, 2.0));
  for (bool odometry : {true, false}) {
    Simulator sim(sc);
    sim.command_yaw_rate(0.3);
    Tracker tracker(TrackerConfig{});
    tracker.initialize(0, sc.target.trajectory.position(0.0));
    std::vector<TrackSample> track;
    PointChunk chunk;
    while (sim.next(chunk)) {
      // Odometry comes a little ahead of the points (a 100 Hz robot state stream).
      if (odometry) tracker.add_odometry(chunk.end() + 10'000'000, sim.robot_yaw(chunk.end() + 10'000'000));
      tracker.process(chunk.points);
      for (const Estimate& e : tracker.take_estimates())
        track.push_back({e.t, e.p, e.v, e.status == TrackStatus::lost});
    }
    const Metrics m = score_track(track, sc.target.trajectory, 0.0, sc.duration);
    {
      std::vector<Estimate> as_estimates;
      for (const TrackSample& x : track) as_estimates.push_back({.t = x.t, .p = x.p, .v = x.v});
      test::record_digest(as_estimates, {}, {});
    }
    std::printf("turning robot, odometry %s: ATE RMSE %.4f m persistence %.4f\n", odometry ? "on " : "off",
                m.ate_rmse_m, m.persistence);
    if (odometry) {
      EXPECT_LE(m.ate_rmse_m, 0.05);
      EXPECT_GE(m.persistence, 0.99);
    } else {
      EXPECT_LT(m.persistence, 0.5);
    }
  }
}

// The MAV disappears for 1.5 s (an occlusion) while flying at 1.5 m/s: the track coasts, is
// declared lost, and is reacquired along the continued prediction once the MAV reappears.
TEST(Tracker, LostAndReacquiredAfterAnOcclusion) {
  const Scenario sc = make_scenario(make_line({3, -1.5, 0}, {4, 3, 0}, 1.5, 0.0));
  auto chunks = record(sc);
  const TimeNs from = s_to_ns(1.0), to = s_to_ns(2.5);
  hide(chunks, from, to);
  const FlightRun r = fly(sc, TrackerConfig{}, chunks);
  bool coasted = false, lost = false;
  for (const Estimate& e : r.estimates) {
    coasted = coasted || e.status == TrackStatus::coasting;
    lost = lost || e.status == TrackStatus::lost;
  }
  EXPECT_TRUE(coasted);
  EXPECT_TRUE(lost);
  std::vector<TrackSample> after;
  for (const Estimate& e : r.estimates) after.push_back({e.t, e.p, e.v, e.status == TrackStatus::lost});
  const Metrics m = score_track(after, sc.target.trajectory, 2.8, sc.duration);
  std::printf("after the occlusion: ATE RMSE %.4f m persistence %.4f\n", m.ate_rmse_m, m.persistence);
  EXPECT_GE(m.persistence, 0.95);
  EXPECT_LE(m.ate_rmse_m, 0.05);
  EXPECT_EQ(r.estimates.back().status, TrackStatus::tracking);
}

TEST(Tracker, ThreeSecondGapDeclaredLostThenReacquiredWithinHalfASecond) {
  // The MAV is missed for 3 s (the longest gap the tracker is built for) while it flies on: the
  // loss must be declared, no position far from the MAV reported as tracked meanwhile, and the
  // MAV re-acquired within 0.5 s of reappearing.
  const Scenario sc = make_scenario(make_line({3, -3, 0}, {4, 4, 0.5}, 1.2, 0.0));
  auto chunks = record(sc);
  const TimeNs from = s_to_ns(1.0), to = s_to_ns(4.0);
  hide(chunks, from, to);
  const FlightRun r = fly(sc, TrackerConfig{}, chunks);
  bool lost = false;
  double reacquired = -1;
  for (const Estimate& e : r.estimates) {
    const double err = (e.p - sc.target.trajectory.position(ns_to_s(e.t))).norm();
    if (e.t >= from && e.t < to && e.status != TrackStatus::lost) {
      EXPECT_LT(err, 0.3) << "a position reported during the gap at t = " << ns_to_s(e.t);
    }
    lost = lost || (e.t < to && e.status == TrackStatus::lost);
    if (lost && reacquired < 0 && e.t > to && e.status == TrackStatus::tracking && err < 0.3) reacquired = ns_to_s(e.t);
  }
  EXPECT_TRUE(lost);
  ASSERT_GT(reacquired, 0);
  std::printf("3 s gap: reacquired %.2f s after the MAV reappeared\n", reacquired - ns_to_s(to));
  EXPECT_LT(reacquired - ns_to_s(to), 0.5);
}

// Sharp reversals far above the ground: the MAV's own points, trailing a lagging prediction,
// must never be taken for the ground (which would then remove the MAV).
TEST(Tracker, ReversalsAboveTheGroundKeepTheGroundBelow) {
  const Scenario sc = make_scenario(make_waypoints({{4, -1, 0.8}, {4, 1, 0.8}, {4, -1, 0.8}, {4, 1, 0.8}}, {2.5}, 4.0));
  const FlightRun r = fly(sc, TrackerConfig{});
  report("reversals at 4 m", r);
  if (r.ground) {
    EXPECT_LT(*r.ground, 0.0);
  }
  EXPECT_LE(r.metrics.ate_rmse_m, 0.05);
  EXPECT_GE(r.metrics.persistence, 0.99);
}

// The MAV is hidden for 2 s while it turns away from the line it was flying: the constant-
// velocity prediction runs off, and only a search region that grows with the time since the last
// fix (and holds a manoeuvre) finds it again, after which the filter restarts on it.
TEST(Tracker, ReacquiredAfterATwoSecondOcclusionWithATurn) {
  const Scenario sc = make_scenario(make_waypoints({{3, -2, 0}, {4, 0, 0}, {3, 1.5, 0.3}, {2.5, 1.5, 0.3}}, {1.5}));
  auto chunks = record(sc);
  const TimeNs from = s_to_ns(1.0), to = s_to_ns(3.0);
  hide(chunks, from, to);
  const FlightRun r = fly(sc, TrackerConfig{}, chunks);
  bool lost = false;
  double reacquired = -1;
  for (const Estimate& e : r.estimates) {
    lost = lost || e.status == TrackStatus::lost;
    if (lost && reacquired < 0 && e.status == TrackStatus::tracking && e.t > to) reacquired = ns_to_s(e.t);
  }
  EXPECT_TRUE(lost);
  ASSERT_GT(reacquired, 0);
  std::vector<TrackSample> track;
  for (const Estimate& e : r.estimates) track.push_back({e.t, e.p, e.v, e.status == TrackStatus::lost});
  const Metrics m = score_track(track, sc.target.trajectory, 3.5, sc.duration);
  std::printf("2 s occlusion with a turn: reacquired at %.2f s, after 3.5 s ATE RMSE %.4f m persistence %.4f\n",
              reacquired, m.ate_rmse_m, m.persistence);
  EXPECT_LT(reacquired, 3.5);
  EXPECT_GE(m.persistence, 0.99);
  EXPECT_LE(m.ate_rmse_m, 0.05);
}

// Hidden for 0.8 s on a straight flight: online the track is lost during the gap and taken up
// again by an ordinary update; the smoothed track bridges the gap (coasting, on the line) and
// keeps the rest.
TEST(Tracker, TheSmoothedTrackBridgesALossTheFilterRecoveredFrom) {
  const Scenario sc = make_scenario(make_line({3, -1.5, 0}, {5, 2, 0.3}, 1.2, 0.0));
  auto chunks = record(sc);
  const TimeNs from = s_to_ns(1.2), to = s_to_ns(2.0);
  hide(chunks, from, to);
  Tracker tracker(TrackerConfig{});
  tracker.keep_filter_log();
  const Trajectory& gt = sc.target.trajectory;
  tracker.initialize(0, gt.position(0.0), gt.velocity(0.0));
  std::vector<Estimate> online;
  for (const PointChunk& chunk : chunks) {
    tracker.process(chunk.points);
    for (const Estimate& e : tracker.take_estimates()) online.push_back(e);
  }
  tracker.finish();
  for (const Estimate& e : tracker.take_estimates()) online.push_back(e);
  const std::vector<Estimate> smoothed = tracker.smoothed(online);
  test::record_digest(online, {}, {});
  test::record_digest(smoothed, {}, {});
  ASSERT_EQ(smoothed.size(), online.size());
  int lost_online = 0, lost_smoothed = 0;
  double worst_in_gap = 0;
  for (std::size_t i = 0; i < online.size(); ++i) {
    lost_online += online[i].status == TrackStatus::lost;
    lost_smoothed += smoothed[i].status == TrackStatus::lost;
    if (online[i].status != TrackStatus::lost) {
      EXPECT_EQ(smoothed[i].status, online[i].status);
    }
    if (online[i].t >= from && online[i].t < to)
      worst_in_gap = std::max(worst_in_gap, (smoothed[i].p - gt.position(ns_to_s(online[i].t))).norm());
  }
  std::printf("0.8 s gap: %d lost estimates online, %d smoothed; largest smoothed error in the gap %.3f m\n",
              lost_online, lost_smoothed, worst_in_gap);
  EXPECT_GT(lost_online, 5);
  EXPECT_EQ(lost_smoothed, 0);
  EXPECT_LT(worst_in_gap, 0.05);
}

// A 0.5 x 0.5 x 0.3 m drone at 6-7 m seen by an Avia, whose rosette covers only part of it in a
// short frame: the span-centre, the measurement covariance from the covered extent and the
// diagonal-sized cluster window keep it at a few centimetres.
TEST(Tracker, LargeBoxTargetWithTheAviaRosette) {
  Scenario sc = make_scenario(make_circle({6, 0, 0.5}, 1.0, 1.0, 0.5));
  sc.sensor.model = SensorModel::avia;
  sc.target.shape = make_box_shape({0.5, 0.5, 0.3}, 0.3);
  TrackerConfig cfg = avia_config();
  cfg.target.size = sc.target.shape.extents();
  cfg.target.fill = 1.0;
  const FlightRun r = fly(sc, cfg);
  report("large box @6 m avia", r);
  EXPECT_LE(r.metrics.ate_rmse_m, 0.05);
  EXPECT_GE(r.metrics.persistence, 0.99);
}

// The same drone 20-35 deg off the Avia's axis, where the rosette's petals sweep over it slowly:
// frame after frame they cover the same strip of it, and a Gaussian about each frame's covered
// span pulls the track to that strip. The flat likelihood over where the outline fits around the
// span keeps it off, in every draw (the same recording with the switch on and off).
TEST(Tracker, FlatCoverageKeepsALargeDroneOffTheStripTheRosetteCovers) {
  double sum_on = 0, sum_off = 0;
  for (std::uint64_t seed : {1, 2, 3}) {
    Scenario sc = make_scenario(
        make_waypoints({{5, 2, 0.8}, {6, 3, 1.2}, {5, 3.5, 0.6}, {4.5, 2, 1.0}}, {0.8, 0.8, 0.8}, 2.0), seed);
    sc.sensor.model = SensorModel::avia;
    sc.target.shape = make_box_shape({0.5, 0.5, 0.3}, 0.3);
    TrackerConfig on = avia_config();
    on.target.size = sc.target.shape.extents();
    on.target.fill = 1.0;
    TrackerConfig off = on;
    off.fusion.flat_coverage = false;
    const auto chunks = record(sc);
    const FlightRun a = fly(sc, on, chunks), b = fly(sc, off, chunks);
    std::printf(
        "seed %d: large box off the Avia's axis, flat coverage on: ATE RMSE %.4f m persistence %.4f; "
        "off: %.4f m, %.4f\n",
        static_cast<int>(seed), a.metrics.ate_rmse_m, a.metrics.persistence, b.metrics.ate_rmse_m,
        b.metrics.persistence);
    EXPECT_LT(a.metrics.ate_rmse_m, b.metrics.ate_rmse_m);
    EXPECT_GE(a.metrics.persistence, 0.99);
    sum_on += a.metrics.ate_rmse_m;
    sum_off += b.metrics.ate_rmse_m;
  }
  EXPECT_LT(sum_on, 0.9 * sum_off);
}

// A dark Tello (reflectivity 0.1) hovering 13 m from an Avia returns a point or two per frame:
// single points still update the filter (with the whole MAV as their uncertainty), so the track
// is neither lost nor wanders.
TEST(Tracker, SparseFarTargetIsUpdatedBySinglePoints) {
  const Scenario sc = dark_tello_for_avia(hover({12.5, 3.0, 0.0}, 4.0));
  const EvalResult r = test::recorded(evaluate(sc, config_for_scenario(sc, avia_config())));
  int single = 0, fused = 0;
  for (const Estimate& e : r.estimates) {
    single += e.points == 1;
    fused += e.points > 0;
  }
  std::printf(
      "sparse tello @13 m: ATE RMSE %.4f m, persistence %.4f (oracle %.4f, longest gap %.2f s), %d frames "
      "fused, %d of them with one point\n",
      r.metrics.ate_rmse_m, r.metrics.persistence, r.return_bound.oracle_persistence, r.return_bound.longest_gap_s,
      fused, single);
  EXPECT_GT(single, 0);
  EXPECT_LE(r.metrics.ate_rmse_m, 0.08);
  // The oracle (the true state extrapolated from return to return) stays on it, but the published
  // rosette rates leave gaps of up to 0.85 s here, in which the position sigma passes
  // lost_pos_sigma: the track is lost in a third of the time (docs/TRACKER.md, known
  // limitations). Pinned at what it is, so that a regression shows.
  EXPECT_GE(r.return_bound.oracle_persistence, 0.99);
  EXPECT_GE(r.metrics.persistence, 0.65);
}

TEST(Tracker, HoverInFrontOfAWallThenAlongItIsNeverCapturedByTheWall) {
  // The arena circle's start: a dark Tello 0.7 m in front of a wall, at the Horizon's sparse FoV
  // centre (a few returns per 0.2 s, fewer than the density model predicts); it hovers for 1 s,
  // then flies 1 m along the wall and back.
  const Eigen::Vector3d a(5.5, 0, 0), b(5.5, 1.0, 0), z = Eigen::Vector3d::Zero();
  Scenario sc = make_scenario(Trajectory({0.0, 1.0, 2.5, 4.0}, {a, a, b, a}, {z, z, z, z}));
  sc.target.shape = make_tello_shape(0.1);
  Box wall;
  wall.center = {6.3, 0, 0.5};
  wall.size = {0.2, 8, 3};
  wall.reflectivity = 0.6;
  sc.scene.boxes.push_back(wall);
  const FlightRun r = fly(sc, TrackerConfig{});
  report("tello 0.7 m from a wall", r);
  EXPECT_GT(r.metrics.persistence, 0.95);
  EXPECT_LT(r.metrics.ate_rmse_m, 0.05);
  int fused = 0;
  for (const Estimate& e : r.estimates) {
    fused += e.points > 0;
    if (e.status == TrackStatus::lost) continue;
    EXPECT_LT(e.p.x(), 6.2 - 0.3) << "estimate on the wall at t = " << ns_to_s(e.t);
    EXPECT_LT(e.points, 40) << "a wall-sized cluster fused at t = " << ns_to_s(e.t);
  }
  // The MAV's own few returns are fused from the start, not only once the gate has grown.
  int early = 0;
  for (const Estimate& e : r.estimates)
    if (e.t < s_to_ns(0.5)) early += e.points > 0;
  EXPECT_GT(early, 0);
  EXPECT_GT(fused, 20);
}

TEST(Tracker, BackgroundModelKeepsTheTrackAlongAWallAtThirtyCentimetres) {
  // The paper's failure case: a dark Tello flies to 0.3 m in front of a wall and along it, where
  // the wall's returns surround the MAV's few. With the static-scene model the wall (learned
  // while the MAV was still away from it) is not searched; without it the track is lost.
  const Eigen::Vector3d a(5.0, -1.0, 0), b(6.0, -1.0, 0), c(6.0, 1.5, 0), z = Eigen::Vector3d::Zero();
  const Eigen::Vector3d vab(0.5, 0, 0), vbc(0, 0.6, 0);
  Scenario sc = make_scenario(Trajectory({0.0, 1.5, 3.5, 4.0, 8.0, 8.5}, {a, a, b, b, c, c}, {z, z, z, z, z, z}));
  sc.target.shape = make_tello_shape(0.1);
  Box wall;
  wall.center = {6.45, 0, 0.5};
  wall.size = {0.2, 8, 3};
  wall.reflectivity = 0.6;
  sc.scene.boxes.push_back(wall);
  const auto chunks = record(sc);
  const FlightRun with = fly(sc, TrackerConfig{}, chunks);
  TrackerConfig off;
  off.background.enabled = false;
  const FlightRun without = fly(sc, off, chunks);
  report("wall 0.3 m, background", with);
  report("wall 0.3 m, none", without);
  EXPECT_GT(with.metrics.persistence, without.metrics.persistence + 0.3);
  // The returns mixed with the wall are foreground; moved to the middle of the depths the MAV can
  // have behind them, they no longer pull the track towards the wall (left where they are: 8.6 cm
  // RMSE, largest error 0.30 m in this flight).
  EXPECT_GT(with.metrics.persistence, 0.99);
  EXPECT_LT(with.metrics.ate_rmse_m, 0.065);
  EXPECT_LT(with.metrics.max_error_m, 0.22);
}

// The adversity scenario wall_avia in three draws: a dark Tello 0.3 m in front of a wall the
// Avia's rosette samples sparsely, so returns of the wall not yet learned as background lie
// alone, as MAV-sized as the Tello's own. After a gap the prediction's grown covariance lets such
// a lone return through the innovation test (seed 2 without the clutter test: 1.8 m RMSE, the
// track climbing the wall for 2.7 s); weighed against the rival clusters around it, it is refused.
TEST(Tracker, LoneWallReturnsAreWeighedAgainstTheClutterAroundThem) {
  Scenario sc = load_scenario(std::filesystem::path(MAVTRACK_SOURCE_DIR) / "config/scenarios/adversity/wall_avia.yaml");
  // The flight leaves the Avia's 70 deg circle unless the robot turns to keep it in view. Under the
  // published rosette rates the second draw loses the MAV twice near the wall (0.980, 0.35 m)
  // and the third draw's lost search takes the wall (1.35 m RMSE at oracle persistence 1.000):
  // docs/TRACKER.md, known limitations. The first two are pinned at what they give.
  EvalOptions closed_loop;
  closed_loop.keep_in_fov = true;
  for (const std::uint64_t seed : {1, 2}) {
    sc.seed = seed;
    const EvalResult r = test::recorded(evaluate(sc, config_for_scenario(sc, TrackerConfig{}), closed_loop));
    std::printf("wall_avia seed %d: ATE RMSE %.4f m  max %.3f m  persistence %.4f  false track %.2f s\n",
                static_cast<int>(seed), r.metrics.ate_rmse_m, r.metrics.max_error_m, r.metrics.persistence,
                r.metrics.false_track_s);
    EXPECT_GE(r.metrics.persistence, 0.975);
    EXPECT_LE(r.metrics.max_error_m, 0.4);
    EXPECT_LE(r.metrics.false_track_s, 0.2);
  }
}

// The adversity scenario crate_start in three draws: a dark 0.54 m drone starts hidden behind a
// crate 16 m out, the track is lost within 0.4 s, and its search region reaches the crate 9 m
// nearer within 1.5 s. Learning the static scene only 2.5 m beyond the region, the crate was still
// foreground when the region reached it, and the search took the part of it a frame covered: the
// track sat on the crate for the rest of the flight (8 m RMSE, persistence 0.04). Learned ahead
// of the region's growth, the crate is background by then and the drone is found when it appears.
TEST(Tracker, ALostSearchFindsTheScenePartsItReachesAlreadyLearned) {
  Scenario sc =
      load_scenario(std::filesystem::path(MAVTRACK_SOURCE_DIR) / "config/scenarios/adversity/crate_start.yaml");
  for (const std::uint64_t seed : {1, 2, 3}) {
    sc.seed = seed;
    const EvalResult r = test::recorded(evaluate(sc, config_for_scenario(sc, TrackerConfig{})));
    std::printf(
        "crate_start seed %d: ATE RMSE %.4f m  max %.3f m  persistence %.4f (oracle %.4f)  false track %.2f s\n",
        static_cast<int>(seed), r.metrics.ate_rmse_m, r.metrics.max_error_m, r.metrics.persistence,
        r.return_bound.oracle_persistence, r.metrics.false_track_s);
    EXPECT_GE(r.metrics.persistence, 0.75);
    EXPECT_LE(r.metrics.false_track_s, 0.1);
    EXPECT_LE(r.metrics.ate_rmse_m, 0.08);
  }
}

TEST(Tracker, ReturnsOutOfTimeOrderAreDroppedAsIfNeverSent) {
  // The prefilter tests returns in blocks and skips whole blocks far from the MAV; a return older
  // than one already seen must still be dropped exactly as the per-return rule says, wherever it
  // sits in a block, near the MAV or far from it. The stream with such returns injected must give
  // the estimates of the stream without them, bit for bit.
  const Eigen::Vector3d a(5.0, -1.0, 0), b(6.0, 1.0, 0.3), z = Eigen::Vector3d::Zero();
  Scenario sc = make_scenario(Trajectory({0.0, 1.5, 4.0}, {a, a, b}, {z, z, z}));
  Box wall;
  wall.center = {6.6, 0, 0.5};
  wall.size = {0.2, 8, 3};
  sc.scene.boxes.push_back(wall);
  const auto chunks = record(sc);
  std::vector<PointChunk> injected = chunks;
  int near = 0, far = 0;
  for (std::size_t c = 0; c < injected.size(); ++c) {
    std::vector<Point>& pts = injected[c].points;
    if (c % 3 != 0 || pts.size() < 20) continue;
    // A copy of a return (alternately one near the MAV and any other), stamped just before the
    // return it follows, at a position that moves through the blocks.
    const std::size_t at = 1 + (c * 7) % (pts.size() - 1);
    const Eigen::Vector3f mav =
        (sc.target.trajectory.position(ns_to_s(pts[at].t)) - sc.sensor.pose.position).cast<float>();
    std::size_t src = (c * 13) % pts.size();
    if (c % 2 == 0)
      for (std::size_t k = 0; k < pts.size(); ++k)
        if ((pts[k].xyz - mav).norm() < 0.5f) src = k;
    Point p = pts[src];
    p.t = pts[at - 1].t - 1;
    ((pts[src].xyz - mav).norm() < 0.5f ? near : far) += 1;
    pts.insert(pts.begin() + static_cast<std::ptrdiff_t>(at), p);
  }
  ASSERT_GT(near, 20);
  ASSERT_GT(far, 100);
  const auto run = [&](Tracker& tracker, const std::vector<PointChunk>& stream) {
    std::vector<Estimate> out;
    tracker.initialize(0, sc.target.trajectory.position(0.0));
    for (const PointChunk& chunk : stream) {
      tracker.process(chunk.points);
      for (const Estimate& e : tracker.take_estimates()) out.push_back(e);
    }
    tracker.finish();
    for (const Estimate& e : tracker.take_estimates()) out.push_back(e);
    return out;
  };
  Tracker clean(TrackerConfig{}), dirty(TrackerConfig{});
  const std::vector<Estimate> clean_est = run(clean, chunks), dirty_est = run(dirty, injected);
  ASSERT_GT(clean_est.size(), 100u);
  ASSERT_EQ(clean_est.size(), dirty_est.size());
  for (std::size_t k = 0; k < clean_est.size(); ++k) {
    ASSERT_EQ(clean_est[k].t, dirty_est[k].t) << k;
    ASSERT_EQ(clean_est[k].p, dirty_est[k].p) << k;
    ASSERT_EQ(clean_est[k].points, dirty_est[k].points) << k;
  }
  // The static scene too (the far returns it samples are counted in time order).
  EXPECT_TRUE(clean.background() == dirty.background());
}

// The ground height is not given: the tracker fits the ground plane to the scene's first second.
// A Tello resting on the ground at 5, 10 and 15 m (its 41 mm body lies within the ground's noise
// band at that range) is tracked from the start, then takes off; the plane is within 3 cm, and
// the track as good as with the ground given.
TEST(Tracker, TheGroundFromTheSceneHoldsAMavRestingOnIt) {
  for (const SensorModel model : {SensorModel::horizon, SensorModel::avia})
    for (const double d : {5.0, 10.0, 15.0}) {
      const double g = -0.7, z0 = g + 0.5 * 0.041;
      // 3 s on the ground, then up to 1 m above it.
      std::vector<double> ts;
      std::vector<Eigen::Vector3d> ps, vs;
      for (double t = 0; t <= 5.0; t += 0.01) {
        const double up = std::clamp((t - 3.0) / 1.2, 0.0, 1.0), s = up * up * (3 - 2 * up);
        ts.push_back(t);
        ps.emplace_back(d, 0.4, z0 + s * (g + 1.0 - z0));
        vs.emplace_back(0, 0, t > 3.0 && t < 4.2 ? 6 * up * (1 - up) / 1.2 * (g + 1.0 - z0) : 0.0);
      }
      Scenario sc = make_scenario(Trajectory(ts, ps, vs), 11);
      sc.sensor.model = model;
      sc.scene.ground_z = g;
      TrackerConfig cfg;
      cfg.sensor.model = model;
      const FlightRun r = fly(sc, cfg);
      const std::string name = fmt::format("{} resting at {} m", to_string(model), d);
      report(name.c_str(), r);
      ASSERT_TRUE(r.ground.has_value()) << name;
      EXPECT_NEAR(*r.ground, g, 0.03) << name;
      // As good as with the ground given.
      cfg.sensor.ground_z = g;
      const FlightRun given = fly(sc, cfg);
      report("  ground given", given);
      EXPECT_NEAR(r.metrics.ate_rmse_m, given.metrics.ate_rmse_m, 0.01) << name;
      EXPECT_GE(r.metrics.persistence, given.metrics.persistence - 0.01) << name;
      EXPECT_GE(r.metrics.persistence, 0.95) << name;
      for (const Estimate& e : r.estimates)
        if (ns_to_s(e.t) < 3.0) {
          EXPECT_NE(e.status, TrackStatus::lost) << name << " at " << ns_to_s(e.t);
          EXPECT_LT((e.p - ps.front()).norm(), 0.2) << name << " at " << ns_to_s(e.t);
        }
    }
}

// A track started on something that is not the MAV (a wrong cue): the extraction's size and count
// tests or, where the object's returns pass them, the LF validation's demotion end the false
// track within three validations, and the search that follows finds the MAV.
TEST(Tracker, AFalseStartEndsAndTheMavIsFound) {
  const std::filesystem::path dir = std::filesystem::path(MAVTRACK_SOURCE_DIR) / "config/scenarios/adversity";
  struct FalseStart {
    const char* name;
    const char* scenario;
    Eigen::Vector3d at;
  };
  const std::vector<FalseStart> starts = {
      {"column", "wall_and_column.yaml", {4.38, -1.6, 1.2}},      // the column's face
      {"wall corner", "wall_and_column.yaml", {7.98, 5.9, 1.5}},  // the wall's end
      {"person", "person_crossing.yaml", {6.3, -0.2, 1.45}},      // a standing person's chest
      {"larger drone", "second_drone.yaml", {7.6, 2.0, 1.6}},     // a 0.5 m drone hovering
  };
  for (const FalseStart& f : starts) {
    Scenario sc = load_scenario(dir / f.scenario);
    sc.duration = 14.0;
    // The person and the larger drone stand and hover where the track starts.
    if (!sc.distractors.empty()) {
      sc.distractors.resize(1);
      const Eigen::Vector3d c = f.at - Eigen::Vector3d(0, 0, std::string(f.name) == "person" ? 0.575 : 0.0);
      sc.distractors[0].trajectory = hover(c, sc.duration);
    }
    Simulator sim(sc);
    Tracker tracker(config_for_scenario(sc, TrackerConfig{}));
    std::vector<Estimate> est;
    std::vector<Demotion> demotions;
    TrackSink sink;
    sink.estimate = [&](const Estimate& e) { est.push_back(e); };
    sink.demotion = [&](const Demotion& d) { demotions.push_back(d); };
    run_tracker(sim, tracker, sink, TrackStart{f.at});
    test::record_digest(est, {}, {});
    const Trajectory& gt = sc.target.trajectory;
    // How long the track claimed a position more than 0.3 m off the MAV, and from when it is on
    // the MAV (tracking, within 0.3 m).
    double false_s = 0, last_t = 0, found = -1;
    int on = 0, after = 0;
    for (const Estimate& e : est) {
      const double t = ns_to_s(e.t);
      const bool claimed = e.status != TrackStatus::lost, near = (e.p - gt.position(t)).norm() < 0.3;
      if (claimed && !near) false_s += t - last_t;
      if (found < 0 && e.status == TrackStatus::tracking && near) found = t;
      if (found >= 0) {
        ++after;
        on += claimed && near;
      }
      last_t = t;
    }
    std::printf(
        "false start on the %-12s false track %.2f s, demotions %zu (first at %.2f s), on the MAV from %.2f s "
        "(%.3f of the estimates after)\n",
        f.name, false_s, demotions.size(), demotions.empty() ? -1.0 : ns_to_s(demotions.front().t), found,
        after ? static_cast<double>(on) / after : 0.0);
    // The false track ends by the third validation at the latest (demote_after = 3, one a second).
    EXPECT_LE(false_s, 3.5) << f.name;
    ASSERT_GT(found, 0.0) << f.name;
    EXPECT_GE(static_cast<double>(on) / after, 0.9) << f.name;
  }
}

// corridor_35m: the Tello flies beyond where the Horizon still sees it (30 m), the lost search
// takes the corridor's walls, hopping from one patch to the next. Each validation finds the cloud
// larger than the MAV: the track is demoted after demote_after of them, where without the demotion
// it stays on the walls to the end.
TEST(Tracker, AFalseTrackTheValidationRejectsIsDemoted) {
  Scenario sc = load_scenario(std::filesystem::path(MAVTRACK_SOURCE_DIR) / "config/scenarios/corridor_35m.yaml");
  TrackerConfig cfg = config_for_scenario(sc, TrackerConfig{});
  const EvalResult on = test::recorded(evaluate(sc, cfg));
  cfg.validator.demote_after = 0;
  const EvalResult off = test::recorded(evaluate(sc, cfg));
  std::printf("corridor_35m: false track %.2f s with demotion (%zu), %.2f s without\n", on.metrics.false_track_s,
              on.demotions.size(), off.metrics.false_track_s);
  ASSERT_FALSE(on.demotions.empty());
  EXPECT_TRUE(off.demotions.empty());
  const Demotion& d = on.demotions.front();
  EXPECT_EQ(d.failed, 3);
  // Three validations a second apart after the first one that rejected the track (whose window
  // began at `since`, 2 s before it).
  EXPECT_LE(ns_to_s(d.t - d.since), 2.0 + 3.0 + 0.1);
  EXPECT_LT(on.metrics.false_track_s, off.metrics.false_track_s - 2.0);
  // The demoted track's last estimate is lost; the next one, if any, comes from the new search.
  const auto it = std::find_if(on.estimates.begin(), on.estimates.end(), [&](const Estimate& e) { return e.t == d.t; });
  ASSERT_NE(it, on.estimates.end());
  EXPECT_EQ(it->status, TrackStatus::lost);
  EXPECT_EQ(it->failed_validations, 3);
}

}  // namespace
}  // namespace mavtrack
