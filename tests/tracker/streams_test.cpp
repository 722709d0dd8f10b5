#include "mavtrack/tracker/streams.hpp"

#include <gtest/gtest.h>

namespace mavtrack {
namespace {

struct StreamsTest : ::testing::Test {
  TrackerConfig cfg;
  DensityModel density{sensor_spec(SensorModel::horizon), cfg.target.size, cfg.target.reflectivity, cfg.target.fill};
  IntegrationPolicy policy{cfg.streams, cfg.target.size, density};
};

TEST_F(StreamsTest, AdaptiveRunsHfAndMfAndTheValidationInTimeOrder) {
  Streams streams(cfg, policy);
  streams.start(0);
  ASSERT_EQ(streams.all().size(), 2u);
  EXPECT_EQ(streams.all()[0].id, StreamId::hf);
  EXPECT_EQ(streams.all()[1].id, StreamId::mf);
  for (Stream& s : streams.all()) {
    const IntegrationDecision d = streams.plan(s, 5.0, 1.0);
    EXPECT_EQ(d.t, 0);
    EXPECT_EQ(s.t_end, s_to_ns(d.integration_s));
  }
  EXPECT_LT(streams.all()[0].t_end, streams.all()[1].t_end);
  EXPECT_EQ(streams.next_event(), streams.all()[0].t_end);
  EXPECT_EQ(streams.due(streams.all()[0].t_end), &streams.all()[0]);
  EXPECT_EQ(streams.due(streams.all()[0].t_end + 1), nullptr);
  EXPECT_DOUBLE_EQ(streams.longest_integration(), streams.all()[1].integration_s);
  EXPECT_EQ(streams.next_validation(), s_to_ns(cfg.streams.lf_period_s));
  streams.validated(s_to_ns(1.0));
  EXPECT_EQ(streams.next_validation(), s_to_ns(1.0 + cfg.streams.lf_period_s));
}

TEST_F(StreamsTest, FixedModeRunsOneStreamAtItsRate) {
  for (const double hz : {100.0, 10.0}) {
    cfg.mode = TrackerMode::fixed;
    cfg.fixed_hz = hz;
    Streams streams(cfg, policy);
    streams.start(s_to_ns(2.0));
    ASSERT_EQ(streams.all().size(), 1u);
    Stream& s = streams.all()[0];
    EXPECT_EQ(s.id, 1.0 / hz <= cfg.streams.hf.max_integration_s ? StreamId::hf : StreamId::mf);
    const IntegrationDecision d = streams.plan(s, 8.0, 0.0);
    EXPECT_DOUBLE_EQ(d.integration_s, 1.0 / hz);
    EXPECT_DOUBLE_EQ(d.expected_points, density.expected_points(8.0, 1.0 / hz, 0.0));
    EXPECT_EQ(s.t_end, s_to_ns(2.0) + s_to_ns(1.0 / hz));
  }
}

}  // namespace
}  // namespace mavtrack
