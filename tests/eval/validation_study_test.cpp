// The validation study: its grid, determinism, placements that stay in view, and the verdicts at a
// moderate distance (the real Tello passes, every distractor fails), plus the ROC helpers.
#include "mavtrack/eval/validation_study.hpp"

#include <gtest/gtest.h>

#include <set>

using namespace mavtrack;

namespace {

ValidationCase make_case(ValidationClass cls, double distance, double speed, std::uint64_t seed,
                         SensorModel sensor = SensorModel::horizon) {
  ValidationCase c;
  c.cls = cls;
  c.sensor = sensor;
  c.distance = distance;
  c.speed = is_static(cls) ? 0.0 : speed;
  c.seed = seed;
  return c;
}

ValidationSample sample(bool tello, double iou, bool dims) {
  ValidationSample s;
  s.c.cls = tello ? ValidationClass::tello : ValidationClass::column;
  s.in_view = true;
  s.result.iou = iou;
  s.result.dimensions_ok = dims;
  return s;
}

}  // namespace

TEST(ValidationStudy, CasesCoverTheGrid) {
  ValidationStudyOptions opt;
  opt.sensors = {SensorModel::horizon, SensorModel::avia};
  opt.distances = {3, 9};
  opt.speeds = {0.5, 2.0};
  opt.seeds = 3;
  const std::vector<ValidationCase> cases = validation_cases(opt);
  EXPECT_EQ(cases.size(), 2u * all_validation_classes().size() * 2 * 2 * 3);
  std::set<std::tuple<int, int, double, double, std::uint64_t>> unique;
  for (const ValidationCase& c : cases) {
    if (is_static(c.cls)) {
      EXPECT_EQ(c.speed, 0.0);
    }
    unique.insert({static_cast<int>(c.sensor), static_cast<int>(c.cls), c.distance, c.speed, c.seed});
  }
  // Static classes trade the speed axis for more seeds: no case is repeated.
  EXPECT_EQ(unique.size(), cases.size());
}

TEST(ValidationStudy, WindowsAreDeterministicPerCase) {
  const ValidationStudyOptions opt;
  const ValidationCase c = make_case(ValidationClass::person, 6, 1.5, 2);
  const ValidationWindow a = simulate_validation_window(c, opt), b = simulate_validation_window(c, opt);
  ASSERT_TRUE(a.in_view);
  ASSERT_EQ(a.points.size(), b.points.size());
  ASSERT_FALSE(a.points.empty());
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i].t, b.points[i].t);
    EXPECT_EQ(a.points[i].p, b.points[i].p);
  }
  // Another seed is another placement.
  const ValidationWindow other = simulate_validation_window(make_case(ValidationClass::person, 6, 1.5, 3), opt);
  EXPECT_NE((other.states.front().p - a.states.front().p).norm(), 0.0);
}

TEST(ValidationStudy, StatesFollowTheObjectAtTheCaseDistanceAndSpeed) {
  const ValidationStudyOptions opt;
  for (ValidationClass cls : all_validation_classes()) {
    const ValidationCase c = make_case(cls, 8, 2.0, 1);
    const ValidationWindow w = simulate_validation_window(c, opt);
    ASSERT_TRUE(w.in_view) << to_string(cls);
    ASSERT_EQ(w.states.size(), static_cast<std::size_t>(opt.window_s * opt.state_rate_hz) + 1);
    const Eigen::Vector3d mid = w.states[w.states.size() / 2].p;
    EXPECT_NEAR(mid.head<2>().norm(), 8.0, 1e-3) << to_string(cls);  // horizontal distance: the middle of the path
    for (const StateSample& s : w.states) EXPECT_NEAR(s.v.norm(), c.speed, 1e-6) << to_string(cls);
  }
}

TEST(ValidationStudy, PathsThatCannotStayInViewAreNotRun) {
  // 6 m of flight at 2 m from the sensor cannot stay inside the Horizon's 82 deg field of view.
  const ValidationSample s =
      run_validation_case(make_case(ValidationClass::tello, 2, 3.0, 1), ValidationStudyOptions{}, ValidatorConfig{});
  EXPECT_FALSE(s.in_view);
  EXPECT_FALSE(s.result.valid);
}

TEST(ValidationStudy, TelloPassesAndDistractorsFailAtModerateRange) {
  const ValidationStudyOptions opt;
  const ValidatorConfig cfg;
  for (const auto& [sensor, seed] : {std::pair{SensorModel::horizon, 1}, std::pair{SensorModel::avia, 2}}) {
    for (ValidationClass cls : all_validation_classes()) {
      const ValidationSample s = run_validation_case(make_case(cls, 6, 1.5, seed, sensor), opt, cfg);
      ASSERT_TRUE(s.in_view);
      const std::string what = std::string(to_string(sensor)) + " " + std::string(to_string(cls));
      EXPECT_GT(s.result.observed_points, 20) << what;
      if (cls == ValidationClass::tello) {
        EXPECT_TRUE(s.result.valid) << what << " iou " << s.result.iou;
      } else {
        EXPECT_FALSE(s.result.valid) << what << " iou " << s.result.iou;
        EXPECT_GT(s.result.observed_points, s.result.expected_points) << what;  // bigger than a Tello
      }
    }
  }
}

TEST(ValidationStudy, RocCountsPassesPerClassAndIgnoresWindowsOutOfView) {
  std::vector<ValidationSample> v{sample(true, 0.6, true), sample(true, 0.4, false), sample(true, 0.1, true),
                                  sample(false, 0.3, false), sample(false, 0.05, true)};
  ValidationSample unseen = sample(true, 0.0, false);
  unseen.in_view = false;
  v.push_back(unseen);
  const RocPoint a = roc_point(v, 0.25, false);
  EXPECT_DOUBLE_EQ(a.tpr, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(a.fpr, 0.5);
  const RocPoint b = roc_point(v, 0.25, true);
  EXPECT_DOUBLE_EQ(b.tpr, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(b.fpr, 0.0);
}

TEST(ValidationStudy, AucIsOneForSeparatedClassesAndOneHalfForIdenticalOnes) {
  std::vector<double> thresholds;
  for (int i = 0; i <= 100; ++i) thresholds.push_back(0.01 * i);
  std::vector<ValidationSample> separated, identical;
  for (int i = 0; i < 20; ++i) {
    separated.push_back(sample(true, 0.5 + 0.02 * i, true));
    separated.push_back(sample(false, 0.02 * i, true));
    identical.push_back(sample(true, 0.05 * i, true));
    identical.push_back(sample(false, 0.05 * i, true));
  }
  EXPECT_NEAR(roc_auc(roc_curve(separated, thresholds, false)), 1.0, 1e-9);
  EXPECT_NEAR(roc_auc(roc_curve(identical, thresholds, false)), 0.5, 0.03);
}
