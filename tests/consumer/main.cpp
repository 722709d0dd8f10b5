// Tracks a synthetic MAV, returns of a Tello-sized patch 5 m in front of the sensor (1000 a
// second, in 10 ms chunks) for one second, and prints what it got (the package test checks it).
#include <cmath>
#include <cstdio>
#include <vector>

#include "mavtrack/tracker/tracker.hpp"

int main() {
  mavtrack::Tracker tracker(mavtrack::TrackerConfig{});
  tracker.initialize(0, Eigen::Vector3d(5, 0, 0));
  std::vector<mavtrack::Point> chunk;
  int estimates = 0, measured = 0;
  mavtrack::Estimate last;
  const auto take = [&] {
    for (const mavtrack::Estimate& e : tracker.take_estimates()) {
      last = e;
      ++estimates;
      measured += e.points > 0;
    }
  };
  for (int k = 0; k < 1000; ++k) {
    mavtrack::Point p;
    p.t = mavtrack::TimeNs{k} * 1'000'000;
    p.xyz = Eigen::Vector3f(5.0f, 0.008f * static_cast<float>(k % 11 - 5), 0.004f * static_cast<float>(k % 7 - 3));
    p.intensity = 20;
    chunk.push_back(p);
    if (chunk.size() == 10) {
      tracker.process(chunk);
      chunk.clear();
      take();
    }
  }
  tracker.finish();
  take();
  // Rounded to decimetres (and -0 printed as 0): the check does not depend on the last digits.
  const auto dm = [](double x) { return std::round(10 * x) / 10 + 0.0; };
  std::printf("%d estimates, %d with points, last at %.1f s: %s at (%.1f, %.1f, %.1f) m\n", estimates, measured,
              mavtrack::ns_to_s(last.t), last.status == mavtrack::TrackStatus::lost ? "lost" : "tracked",
              dm(last.p.x()), dm(last.p.y()), dm(last.p.z()));
  return measured > 0 ? 0 : 1;
}
