#include "mavtrack/tracker/point_window.hpp"

#include <gtest/gtest.h>

namespace mavtrack {
namespace {

TEST(PointWindow, WindowsAreHalfOpenAndSurviveCompaction) {
  PointWindow w;
  constexpr int n = 100000;  // well beyond the compaction threshold
  for (int i = 0; i < n; ++i) w.push({Eigen::Vector3f(float(i), 0, 0), TimeNs(i) * 1000});
  EXPECT_EQ(w.size(), std::size_t(n));
  auto s = w.between(10'000, 20'000);
  ASSERT_EQ(s.size(), 10u);
  EXPECT_EQ(s.front().t, 10'000);
  EXPECT_EQ(s.back().t, 19'000);
  w.drop_before(TimeNs(90'000) * 1000);  // compacts: most of the buffer is dead
  EXPECT_EQ(w.size(), std::size_t(10000));
  EXPECT_TRUE(w.between(0, TimeNs(90'000) * 1000).empty());
  s = w.between(TimeNs(95'000) * 1000, TimeNs(95'003) * 1000);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].p.x(), 95000.f);
  w.push({Eigen::Vector3f::Zero(), TimeNs(n) * 1000});
  EXPECT_EQ(w.between(TimeNs(n) * 1000, TimeNs(n) * 1000 + 1).size(), 1u);
  w.clear();
  EXPECT_EQ(w.size(), 0u);
}

}  // namespace
}  // namespace mavtrack
