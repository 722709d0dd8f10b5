// The smoother over a whole simulated flight (its unit tests: smoother_test.cpp).
#include <gtest/gtest.h>

#include <cstdio>

#include "mavtrack/eval/run.hpp"
#include "mavtrack/sim/scene.hpp"
#include "mavtrack/tracker/smoother.hpp"
#include "support/output_digest.hpp"

namespace mavtrack {
namespace {

// A 0.5 m drone circling 6 m in front of an Avia: the rosette covers a strip of it per frame,
// and the strip's sweep moves each frame's centre; smoothed over the flight, the track is more
// accurate than online.
TEST(Smoother, SmoothedTrackOfARosetteSweptDroneIsMoreAccurate) {
  for (std::uint64_t seed : {1, 2, 3}) {
    Scenario sc;
    sc.seed = seed;
    sc.sensor.model = SensorModel::avia;
    sc.scene.ground_z = -1.0;
    sc.target.shape = make_box_shape({0.5, 0.5, 0.3}, 0.3);
    sc.target.trajectory = make_circle({6, 0, 0.5}, 1.0, 1.0, 1.0);
    sc.duration = sc.target.trajectory.end();
    TrackerConfig cfg;
    cfg.target.fill = 1.0;
    const EvalResult r = test::recorded(evaluate(sc, cfg, {}));
    std::printf("seed %d: online %.4f m, smoothed %.4f m ATE RMSE; persistence %.3f / %.3f\n", static_cast<int>(seed),
                r.metrics.ate_rmse_m, r.smoothed_metrics.ate_rmse_m, r.metrics.persistence,
                r.smoothed_metrics.persistence);
    ASSERT_EQ(r.smoothed.size(), r.estimates.size());
    EXPECT_LT(r.smoothed_metrics.ate_rmse_m, 0.9 * r.metrics.ate_rmse_m);
    EXPECT_GE(r.smoothed_metrics.persistence, r.metrics.persistence);
  }
}

}  // namespace
}  // namespace mavtrack
