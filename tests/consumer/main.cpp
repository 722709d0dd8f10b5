// Tracks a synthetic MAV-sized cluster 5 m in front of the sensor for half a second and prints
// the last estimate (the package test checks it).
#include <cstdio>
#include <vector>

#include "mavtrack/tracker/tracker.hpp"

int main() {
  mavtrack::Tracker tracker(mavtrack::TrackerConfig{});
  tracker.initialize(0, Eigen::Vector3d(5, 0, 0));
  // 10 kHz of returns on a 10 cm patch facing the sensor, in 10 ms chunks.
  std::vector<mavtrack::Point> chunk;
  std::size_t estimates = 0;
  mavtrack::Estimate last;
  for (int k = 0; k < 5000; ++k) {
    mavtrack::Point p;
    p.t = mavtrack::TimeNs{k} * 100'000;
    p.xyz = Eigen::Vector3f(5.0f, 0.01f * static_cast<float>(k % 11 - 5), 0.01f * static_cast<float>(k % 7 - 3));
    p.intensity = 50;
    chunk.push_back(p);
    if (chunk.size() == 100) {
      tracker.process(chunk);
      chunk.clear();
      for (const mavtrack::Estimate& e : tracker.take_estimates()) last = e, ++estimates;
    }
  }
  tracker.finish();
  for (const mavtrack::Estimate& e : tracker.take_estimates()) last = e, ++estimates;
  const char* status = last.status == mavtrack::TrackStatus::lost ? "lost" : "tracked";
  std::printf("%zu estimates, last at %.1f s: %s at (%.1f, %.1f, %.1f) m\n", estimates, mavtrack::ns_to_s(last.t),
              status, last.p.x(), last.p.y(), last.p.z());
  return estimates > 0 ? 0 : 1;
}
