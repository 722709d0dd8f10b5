#include "mavtrack/sim/scan_pattern.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mavtrack/core/pose.hpp"
#include "mavtrack/sim/scenario.hpp"
#include "mavtrack/sim/simulator.hpp"

namespace mavtrack {
namespace {

double az_deg(const Eigen::Vector3d& d) { return rad_to_deg(std::atan2(d.y(), d.x())); }
double el_deg(const Eigen::Vector3d& d) { return rad_to_deg(std::atan2(d.z(), d.head<2>().norm())); }
double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return rad_to_deg(std::atan2(a.cross(b).norm(), a.dot(b)));
}
double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}
double median(std::vector<double> v) { return quantile(std::move(v), 0.5); }

// How far (deg) a direction lies outside the data-sheet FoV, 0 inside.
double fov_excess_deg(const SensorSpec& s, const Eigen::Vector3d& d) {
  if (s.in_fov(d)) return 0.0;
  const double el = el_deg(d), lo = s.fov_v_min_deg, hi = s.fov_v_min_deg + s.fov_v_deg;
  const double el_out = std::max({0.0, lo - el, el - hi});
  if (s.spinning) return el_out;
  if (s.circular_fov) {
    // Deflection off the x axis against the ellipse's half-angle in that direction.
    const double theta = rad_to_deg(std::atan2(d.tail<2>().norm(), d.x()));
    const double psi = std::atan2(d.z(), d.y()), a = 0.5 * s.fov_h_deg, b = 0.5 * s.fov_v_deg;
    return std::max(0.0, theta - a * b / std::hypot(b * std::cos(psi), a * std::sin(psi)));
  }
  // Rounded rectangle in (azimuth, elevation).
  const double rc = s.corner_radius_deg, ha = 0.5 * s.fov_h_deg, hv = 0.5 * s.fov_v_deg;
  const double da = std::abs(az_deg(d)) - (ha - rc), de = std::abs(el - (lo + hv)) - (hv - rc);
  return std::max(0.0, std::hypot(std::max(da, 0.0), std::max(de, 0.0)) - rc);
}

struct Extent {
  double az_lo, az_hi, el_lo, el_hi;
};
Extent extent(const ScanPattern& p, std::int64_t n, double q) {
  std::vector<double> az, el;
  for (std::int64_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d = p.direction(i);
    az.push_back(az_deg(d));
    el.push_back(el_deg(d));
  }
  return {quantile(az, q), quantile(az, 1 - q), quantile(el, q), quantile(el, 1 - q)};
}

// Published Livox coverage curves (0.28 deg cells), +-5 percentage points.
TEST(ScanPattern, HorizonCoverageMatchesPublishedCurve) {
  const ScanPattern p(SensorModel::horizon, 1);
  EXPECT_GE(fov_coverage(p, 0.1), 0.60 - 0.05);  // published: 60-65 %
  EXPECT_LE(fov_coverage(p, 0.1), 0.65 + 0.05);
  EXPECT_NEAR(fov_coverage(p, 0.2), 0.84, 0.05);
  EXPECT_NEAR(fov_coverage(p, 0.3), 0.93, 0.05);
  EXPECT_NEAR(fov_coverage(p, 0.5), 0.99, 0.05);
}

TEST(ScanPattern, Mid40CoverageMatchesPublishedCurve) {
  const ScanPattern p(SensorModel::mid40, 1);
  EXPECT_NEAR(fov_coverage(p, 0.1), 0.20, 0.05);
  // The published prism rates fill the rosette slightly faster early on than Livox's curve:
  // 50.9 % at 0.3 s (docs/SIMULATOR.md), hence 6 points here.
  EXPECT_NEAR(fov_coverage(p, 0.3), 0.45, 0.06);
  EXPECT_NEAR(fov_coverage(p, 0.5), 0.67, 0.05);
  EXPECT_NEAR(fov_coverage(p, 1.0), 0.93, 0.05);
}

TEST(ScanPattern, CoverageGrowsWithIntegrationTime) {
  for (SensorModel m : all_sensor_models()) {
    const ScanPattern p(m, 3);
    double prev = 0;
    for (double t : {0.05, 0.1, 0.2, 0.5}) {
      const double c = fov_coverage(p, t);
      EXPECT_GT(c, prev) << to_string(m) << " at " << t << " s";
      EXPECT_LE(c, 1.0);
      prev = c;
    }
  }
}

// A pattern that retraces itself (e.g. all points in one direction) must score low.
TEST(ScanPattern, CoverageCountsCellsNotPoints) {
  const ScanPattern p(SensorModel::mid40, 1);
  EXPECT_LT(fov_coverage(p, 0.01), 0.05);
  EXPECT_EQ(fov_coverage(p, 0.0), 0.0);
}

TEST(ScanPattern, SameSeedIsDeterministic) {
  for (SensorModel m : all_sensor_models()) {
    const ScanPattern a(m, 42), b(m, 42);
    for (std::int64_t i : {0, 1, 977, 123456, 9876543}) EXPECT_EQ(a.direction(i), b.direction(i)) << to_string(m);
  }
}

TEST(ScanPattern, SeedsGiveDifferentButStatisticallyEqualPatterns) {
  for (SensorModel m : all_sensor_models()) {
    const ScanPattern a(m, 1), b(m, 2);
    std::vector<double> diff;
    for (std::int64_t i = 0; i < 2000; ++i) diff.push_back(angle_deg(a.direction(i), b.direction(i)));
    EXPECT_GT(median(diff), 1.0) << to_string(m) << ": seeds must change the prism phases";

    for (double t : {0.1, 0.3}) EXPECT_NEAR(fov_coverage(a, t), fov_coverage(b, t), 0.04) << to_string(m) << " " << t;
    const auto n = static_cast<std::int64_t>(0.3 * a.spec().point_rate);
    const Extent ea = extent(a, n, 0.005), eb = extent(b, n, 0.005);
    EXPECT_NEAR(ea.el_hi - ea.el_lo, eb.el_hi - eb.el_lo, 1.5) << to_string(m);
    if (!a.spec().spinning) {
      EXPECT_NEAR(ea.az_hi - ea.az_lo, eb.az_hi - eb.az_lo, 1.5) << to_string(m);
    }
  }
}

TEST(ScanPattern, DirectionsStayInsideAndFillTheFov) {
  for (SensorModel m : all_sensor_models()) {
    const ScanPattern p(m, 7);
    const SensorSpec& s = p.spec();
    const auto n = static_cast<std::int64_t>(0.5 * s.point_rate);
    double worst = 0;
    for (std::int64_t i = 0; i < n; ++i) {
      const Eigen::Vector3d d = p.direction(i);
      ASSERT_NEAR(d.norm(), 1.0, 1e-12);
      worst = std::max(worst, fov_excess_deg(s, d));
    }
    EXPECT_LE(worst, p.overscan_deg() + 1e-9) << to_string(m);
    const Extent e = extent(p, n, 0.0);
    EXPECT_GE(e.el_hi - e.el_lo, 0.95 * s.fov_v_deg) << to_string(m);
    EXPECT_LE(e.el_hi - e.el_lo, s.fov_v_deg + 2 * p.overscan_deg() + 1e-9) << to_string(m);
    EXPECT_GE(e.az_hi - e.az_lo, (s.spinning ? 0.97 : 0.95) * s.fov_h_deg) << to_string(m);
  }
}

TEST(ScanPattern, RoundRobinLinesAndPointSpacing) {
  const std::vector<std::pair<SensorModel, double>> spacing_ns = {
      {SensorModel::horizon, 4166.67}, {SensorModel::avia, 4166.67},  {SensorModel::tele15, 4166.67},
      {SensorModel::mid40, 10000.0},   {SensorModel::mid70, 10000.0}, {SensorModel::mid360, 5000.0}};
  for (const auto& [m, dt] : spacing_ns) {
    const ScanPattern p(m, 1);
    for (std::int64_t i : {0, 1, 5, 6, 7, 1001, 240001}) EXPECT_EQ(p.line(i), i % p.spec().lasers);
    EXPECT_NEAR(static_cast<double>(p.time(240000) - p.time(0)) / 240000.0, dt, 0.01) << to_string(m);
    for (std::int64_t i : {0, 1, 2, 3, 1000, 12345}) {
      EXPECT_LE(std::abs(static_cast<double>(p.time(i + 1) - p.time(i)) - dt), 1.0);
      EXPECT_EQ(p.first_index_at(p.time(i)), i);
      EXPECT_EQ(p.first_index_at(p.time(i) + 1), i + 1);
    }
  }
}

// The Horizon's six lasers fire round-robin from a vertical stack ~0.9 deg apart.
TEST(ScanPattern, HorizonLaserStack) {
  const ScanPattern p(SensorModel::horizon, 5);
  std::vector<double> up;
  for (std::int64_t i = 0; i < 6000; i += 6) up.push_back(el_deg(p.direction(i + 3)) - el_deg(p.direction(i + 2)));
  EXPECT_NEAR(median(up), 0.9, 0.1);
  const ScanPattern single(SensorModel::mid40, 5);
  EXPECT_EQ(single.spec().lasers, 1);
}

// ---- Comparison with a real Horizon scan (../shared/data/livox beside the checkout) -----------------------

struct RealScan {
  std::vector<Eigen::Vector3d> xyz;  // raw firing order; (0,0,0) = no return
};

bool load_pcd(const std::string& path, RealScan& out) {
  std::ifstream f(path);
  if (!f) return false;
  std::string line;
  bool data = false;
  while (std::getline(f, line)) {
    if (!data) {
      data = line.rfind("DATA ascii", 0) == 0;
      continue;
    }
    std::istringstream s(line);
    double x, y, z;
    if (s >> x >> y >> z) out.xyz.emplace_back(x, y, z);
  }
  return !out.xyz.empty();
}

struct ScanStats {
  double az_extent, el_extent, d1, d6;
};
ScanStats stats_of(const std::vector<Eigen::Vector3d>& dirs, const std::vector<bool>& valid) {
  std::vector<double> az, el, d1, d6;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    if (!valid[i]) continue;
    az.push_back(az_deg(dirs[i]));
    el.push_back(el_deg(dirs[i]));
    if (i >= 1 && valid[i - 1]) d1.push_back(angle_deg(dirs[i], dirs[i - 1]));
    if (i >= 6 && valid[i - 6]) d6.push_back(angle_deg(dirs[i], dirs[i - 6]));
  }
  return {quantile(az, 0.995) - quantile(az, 0.005), quantile(el, 0.995) - quantile(el, 0.005), median(d1), median(d6)};
}

// ---- Mid-360: spinning head, swept line of four lasers (docs/SIMULATOR.md) ---------------------

// Centre of the laser line at group g (shots 4g .. 4g+3): the lasers' offsets along the line
// cancel in the mean.
Eigen::Vector3d group_centre(const ScanPattern& p, std::int64_t g) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (std::int64_t k = 0; k < 4; ++k) c += p.direction(4 * g + k);
  return c.normalized();
}
constexpr std::int64_t kMid360Rate = 200000;

TEST(Mid360Pattern, SpinsAt182RevPerSecondWithDecreasingAzimuthAndItsRateVariation) {
  const ScanPattern p(SensorModel::mid360, 4);
  // Unwrapped azimuth of the line centre over 1 s.
  std::vector<double> az{az_deg(group_centre(p, 0))};
  for (std::int64_t g = 1; g < kMid360Rate / 4; ++g) {
    double d = az_deg(group_centre(p, g)) - std::fmod(az.back(), 360.0);
    d -= 360.0 * std::round(d / 360.0);
    az.push_back(az.back() + d);
  }
  const double rev_per_s = (az.back() - az.front()) / 360.0 * kMid360Rate / 4 / static_cast<double>(az.size() - 1);
  EXPECT_NEAR(rev_per_s, -182.4, 0.1);
  // -4 % at the top of the sweep (t = 0, 0.1 s, ...), +3 % at the bottom (0.05 s, ...), from the
  // azimuth travelled in +-1 ms around each.
  auto local = [&](double t) {
    const auto g = static_cast<std::size_t>(t * kMid360Rate / 4), w = static_cast<std::size_t>(0.001 * kMid360Rate / 4);
    return (az[g + w] - az[g - w]) / 360.0 / 0.002 / rev_per_s;
  };
  EXPECT_NEAR(local(0.1), 0.96, 0.005);
  EXPECT_NEAR(local(0.5), 0.96, 0.005);
  EXPECT_NEAR(local(0.15), 1.03, 0.005);
  EXPECT_NEAR(local(0.25), 1.03, 0.005);
  for (double t = 0.11; t < 0.2; t += 0.01) {
    EXPECT_GT(local(t), 0.955);
    EXPECT_LT(local(t), 1.035);
  }
  // Mean step per shot and the ring spacing of one laser.
  EXPECT_NEAR(360.0 * rev_per_s / kMid360Rate, -0.328, 0.002);
}

TEST(Mid360Pattern, ElevationSweepsAt10HzBetweenTheDocumentedExtremes) {
  const ScanPattern p(SensorModel::mid360, 4);
  const std::int64_t groups = 3 * kMid360Rate / 10 / 4;  // 0.3 s
  std::vector<double> el;
  for (std::int64_t g = 0; g < groups; ++g) el.push_back(el_deg(group_centre(p, g)));
  const double dt = 4.0 / kMid360Rate;
  for (int cycle = 0; cycle < 3; ++cycle) {
    const auto lo = static_cast<std::size_t>(cycle * 0.1 / dt),
               mid = static_cast<std::size_t>((cycle + 0.5) * 0.1 / dt);
    const auto hi = static_cast<std::size_t>((cycle + 1) * 0.1 / dt);
    const auto top = std::max_element(el.begin() + static_cast<std::ptrdiff_t>(lo > 0 ? lo - 500 : 0),
                                      el.begin() + static_cast<std::ptrdiff_t>(lo + 500));
    const auto bottom =
        std::min_element(el.begin() + static_cast<std::ptrdiff_t>(lo), el.begin() + static_cast<std::ptrdiff_t>(hi));
    EXPECT_NEAR(*top, 47.8, 0.1) << "cycle " << cycle;
    EXPECT_NEAR(*bottom, -4.2, 0.1) << "cycle " << cycle;
    EXPECT_NEAR(static_cast<double>(top - el.begin()) * dt, cycle * 0.1, 0.0005) << "cycle " << cycle;
    EXPECT_NEAR(static_cast<double>(bottom - el.begin()) * dt, (cycle + 0.5) * 0.1, 0.0005) << "cycle " << cycle;
    EXPECT_NEAR(el[mid], -4.2, 0.1);
  }
  // Triangle-like: steepest at 1.45 deg/ms (a sine of the same extremes would reach 1.63).
  double steepest = 0;
  for (std::size_t g = 50; g + 50 < el.size(); ++g)
    steepest = std::max(steepest, std::abs(el[g + 50] - el[g - 50]) / (100 * dt * 1000));
  EXPECT_NEAR(steepest, 1.45, 0.03);
  // Beam centres (not the line's centre) reach -7.2 .. +52.2 deg.
  const Extent e = extent(p, kMid360Rate, 0.0);
  EXPECT_NEAR(e.el_lo, -7.2, 0.1);
  EXPECT_NEAR(e.el_hi, 52.2, 0.3);
}

TEST(Mid360Pattern, PrecessesBy87DegreesPerFrameAndNearlyRepeatsAfterFourFrames) {
  const ScanPattern p(SensorModel::mid360, 9);
  const std::int64_t frame = kMid360Rate / 10;
  for (std::int64_t g : {0, 1234, 3777, 4501}) {
    // Line centres: a single beam's azimuth also moves with its place on the turning line.
    const Eigen::Vector3d a = group_centre(p, g), b = group_centre(p, g + frame / 4), c = group_centre(p, g + frame);
    double d1 = az_deg(b) - az_deg(a), d4 = az_deg(c) - az_deg(a);
    d1 -= 360.0 * std::round(d1 / 360.0);
    d4 -= 360.0 * std::round(d4 / 360.0);
    EXPECT_NEAR(d1, -87.0, 0.2) << g;
    EXPECT_NEAR(d4, 12.0, 0.5) << g;
    EXPECT_NEAR(el_deg(b), el_deg(a), 0.1) << g;
  }
}

TEST(Mid360Pattern, FourLasersRoundRobinOnAShortLineThatTurnsWithAzimuth) {
  const ScanPattern p(SensorModel::mid360, 2);
  std::vector<double> steps, lengths, vertical_at_90, vertical_at_0;
  for (std::int64_t g = 0; g < kMid360Rate / 4; g += 7) {
    // Local (east, up) offsets of the four beams from the centre, with the head's motion during
    // the four shots removed (measured on the same laser one group later).
    const Eigen::Vector3d c = group_centre(p, g);
    const Eigen::Vector3d up0 = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d east = up0.cross(c).normalized(), up = c.cross(east);
    std::array<Eigen::Vector2d, 4> o;
    for (std::int64_t k = 0; k < 4; ++k) {
      const Eigen::Vector3d d = p.direction(4 * g + k), next = p.direction(4 * g + 4 + k);
      const Eigen::Vector3d motion = (next - d) / 4.0;
      const Eigen::Vector3d at_centre_time = d - (static_cast<double>(k) - 1.5) * motion;
      o[static_cast<std::size_t>(k)] =
          Eigen::Vector2d(rad_to_deg(at_centre_time.dot(east)), rad_to_deg(at_centre_time.dot(up)));
    }
    for (std::size_t k = 1; k < 4; ++k) steps.push_back((o[k] - o[k - 1]).norm());
    const Eigen::Vector2d line = o[3] - o[0];
    lengths.push_back(line.norm());
    const double t = static_cast<double>(4 * g) / kMid360Rate, phase = std::fmod(t, 0.1);
    if (phase > 0.002 && phase < 0.098) continue;  // the top of the sweep
    const double az = std::fmod(az_deg(c) + 360.0, 180.0);
    const double steepness = std::abs(line.y()) / line.norm();  // 1: vertical
    if (std::abs(az - 90.0) < 10.0) vertical_at_90.push_back(steepness);
    if (az < 10.0 || az > 170.0) vertical_at_0.push_back(steepness);
  }
  EXPECT_GE(quantile(steps, 0.01), 1.4);
  EXPECT_LE(quantile(steps, 0.99), 2.8);
  EXPECT_GE(quantile(lengths, 0.0), 4.5);
  EXPECT_LE(quantile(lengths, 1.0), 8.4);
  ASSERT_GT(vertical_at_90.size(), 10u);
  ASSERT_GT(vertical_at_0.size(), 10u);
  EXPECT_GT(median(vertical_at_90), 0.95);  // nearly vertical near azimuth 90 / 270
  EXPECT_LT(median(vertical_at_0), 0.25);   // nearly horizontal near 0 / 180
  for (std::int64_t i : {0, 1, 2, 3, 4, 199999}) EXPECT_EQ(p.line(i), i % 4);
}

// The coverage table of Livox's Mid-360 scan table (docs/SIMULATOR.md), within 3 points.
TEST(Mid360Pattern, CoverageMatchesLivoxTable) {
  const ScanPattern p(SensorModel::mid360, 1);
  const std::vector<double> c05 = fov_coverage_curve(p, {0.1, 1.0}, 0.5),
                            c028 = fov_coverage_curve(p, {0.1, 1.0}, 0.28);
  EXPECT_NEAR(c05[0], 0.238, 0.03);
  EXPECT_NEAR(c05[1], 0.857, 0.03);
  EXPECT_NEAR(c028[0], 0.081, 0.03);
  EXPECT_NEAR(c028[1], 0.531, 0.03);
}

// ---- Tele-15 ------------------------------------------------------------------------------------

// A real Tele-15 scan has the simulator's extent and consecutive-shot step, but the median angle
// from shot i to i+6 (the same laser one round later) is about half of what the simulator gave
// with its former prism rates (0.176 deg; extent 14.3 x 15.2 deg, step 0.347 deg).
TEST(Tele15Pattern, SameLaserStepIsHalfTheFormerOne) {
  const ScanPattern p(SensorModel::tele15, 1);
  const auto n = static_cast<std::int64_t>(0.1 * p.spec().point_rate);
  std::vector<Eigen::Vector3d> d;
  for (std::int64_t i = 0; i < n; ++i) d.push_back(p.direction(i));
  const ScanStats st = stats_of(d, std::vector<bool>(d.size(), true));
  std::printf("tele15: extent %.1f x %.1f deg, median step %.3f deg, step i..i+6 %.3f deg\n", st.az_extent,
              st.el_extent, st.d1, st.d6);
  EXPECT_NEAR(st.d6, 0.5 * 0.176, 0.015);
  EXPECT_NEAR(st.d1, 0.347, 0.02);
  EXPECT_NEAR(st.az_extent, 14.3, 0.3);
  EXPECT_NEAR(st.el_extent, 15.2, 0.3);
}

class RealHorizonScan : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string path = std::string(MAVTRACK_SHARED_DIR) + "/data/livox/horizon_scan_0.1s.pcd";
    if (!std::filesystem::exists(path) || !load_pcd(path, real_))
      GTEST_SKIP() << "real Horizon scan not found at " << path << " (reference data dir absent)";
  }
  RealScan real_;
};

TEST_F(RealHorizonScan, PatternStatisticsMatch) {
  const std::size_t n = real_.xyz.size();
  ASSERT_EQ(n, 23986u);
  std::vector<Eigen::Vector3d> rd;
  std::vector<bool> rvalid;
  for (const Eigen::Vector3d& p : real_.xyz) {
    rvalid.push_back(p.squaredNorm() > 0);
    rd.push_back(rvalid.back() ? p.normalized() : Eigen::Vector3d::UnitX());
  }
  const ScanStats real = stats_of(rd, rvalid);
  // Simulated directions, all points valid, same 0.1 s.
  const ScanPattern pattern(SensorModel::horizon, 1);
  std::vector<Eigen::Vector3d> sd;
  for (std::size_t i = 0; i < n; ++i) sd.push_back(pattern.direction(static_cast<std::int64_t>(i)));
  const ScanStats sim = stats_of(sd, std::vector<bool>(n, true));
  std::printf("real: extent %.1f x %.1f deg, median step %.3f deg, step i..i+6 %.3f deg\n", real.az_extent,
              real.el_extent, real.d1, real.d6);
  std::printf("sim:  extent %.1f x %.1f deg, median step %.3f deg, step i..i+6 %.3f deg\n", sim.az_extent,
              sim.el_extent, sim.d1, sim.d6);
  // The real scan misses the sky and part of the FoV edges (no returns), so its percentile
  // extent may be slightly smaller than the full pattern's.
  EXPECT_NEAR(sim.az_extent, real.az_extent, 2.0);
  EXPECT_NEAR(sim.el_extent, real.el_extent, 1.0);
  // Consecutive points: the next laser of the stack (~0.9 deg); i..i+6: the same laser one
  // firing round later, i.e. the sweep speed.
  EXPECT_NEAR(sim.d1, real.d1, 0.05);
  EXPECT_NEAR(sim.d6, real.d6, 0.04);
}

TEST_F(RealHorizonScan, OpenSceneNoReturnsBracketTheRealRoadScene) {
  const std::size_t n = real_.xyz.size();
  // Real: no-return ratio and where the returns are. The mount is nearly level (pitched down
  // 0.43 deg, horizon_scan_0.1s.extrinsic.txt), so "below the horizon" is elevation < 0.43 deg.
  const double pitch = -0.0075;  // rad, from the lidar-to-vehicle rotation
  auto below_horizon = [&](const Eigen::Vector3d& p) {
    return std::cos(pitch) * p.z() + std::sin(pitch) * p.x() < 0;  // world-frame z < 0
  };
  std::size_t real_none = 0, real_below = 0;
  for (const Eigen::Vector3d& p : real_.xyz) {
    if (p.squaredNorm() == 0)
      ++real_none;
    else if (below_horizon(p))
      ++real_below;
  }
  const double real_nr = static_cast<double>(real_none) / static_cast<double>(n);
  const double real_below_per_beam = static_cast<double>(real_below) / static_cast<double>(n);
  const double real_above_per_beam = 1.0 - real_nr - real_below_per_beam;

  // Simulated: the same sensor 1.909 m above an open road (no buildings, no vehicles).
  Scenario sc;
  sc.seed = 3;
  sc.duration = 0.1;
  sc.sensor.model = SensorModel::horizon;
  sc.sensor.pose.position = Eigen::Vector3d(0, 0, 1.909);
  sc.sensor.pose.pitch = pitch;
  sc.scene.ground_z = 0.0;
  sc.scene.ground_reflectivity = 0.2;  // asphalt, 10-20 %
  Simulator sim(sc);
  PointChunk chunk;
  std::size_t total = 0, none = 0, below = 0;
  while (sim.next(chunk))
    for (const Point& p : chunk.points) {
      ++total;
      if (p.is_no_return())
        ++none;
      else if (below_horizon(p.xyz.cast<double>()))
        ++below;
    }
  ASSERT_NEAR(static_cast<double>(total), static_cast<double>(n), 30.0);
  const double sim_nr = static_cast<double>(none) / static_cast<double>(total);
  const double sim_below_frac = static_cast<double>(below) / static_cast<double>(total - none);
  const double sim_below_per_beam = static_cast<double>(below) / static_cast<double>(total);
  std::printf("no-return ratio: real %.3f, open scene %.3f; real returns above the horizon %.3f of beams\n", real_nr,
              sim_nr, real_above_per_beam);
  std::printf("returns below the horizon per beam: real %.3f, open scene %.3f (%.3f of the returns)\n",
              real_below_per_beam, sim_below_per_beam, sim_below_frac);
  // Open scene minus road scene: sim_nr - real_nr = real_above + (real_below - sim_below). An
  // open scene has nothing above the horizon, so it has at least the real no-returns (5 points
  // of slack for a brighter simulated road), and at most those plus every real return from
  // above the horizon (buildings, trees, vehicles) plus the 10-point allowance for the
  // below-horizon difference checked next.
  EXPECT_GE(sim_nr, real_nr - 0.05);
  EXPECT_LE(sim_nr, real_nr + real_above_per_beam + 0.10);
  // Every open-scene return is the ground, below the horizon.
  EXPECT_GT(sim_below_frac, 0.99);
  // Below the horizon both scenes mostly see the road: the same share of beams returns within
  // 10 points (the real road also has kerbs and car bodies, and shadows behind them).
  EXPECT_NEAR(sim_below_per_beam, real_below_per_beam, 0.10);
}

// Prints the coverage table of docs/SIMULATOR.md:
//   sim_test --gtest_filter=ScanPattern.DISABLED_PrintCoverageTable --gtest_also_run_disabled_tests
TEST(ScanPattern, DISABLED_PrintCoverageTable) {
  const std::vector<double> times = {0.05, 0.1, 0.2, 0.3, 0.5, 1.0};
  std::printf("| model |");
  for (double t : times) std::printf(" %.2f s |", t);
  std::printf("\n|---|");
  for (std::size_t k = 0; k < times.size(); ++k) std::printf("---|");
  std::printf("\n");
  for (SensorModel m : all_sensor_models()) {
    const ScanPattern p(m, 1);
    std::printf("| %s |", std::string(to_string(m)).c_str());
    for (double t : times) std::printf(" %.1f %% |", 100.0 * fov_coverage(p, t));
    std::printf("\n");
  }
}

}  // namespace
}  // namespace mavtrack
