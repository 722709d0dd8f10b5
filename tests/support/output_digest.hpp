// A digest of everything the tracker emits (estimates, decisions, validations), bit for bit:
// scripts/check-identical.sh compares these before and after a change that must not change
// behaviour. With MAVTRACK_DIGEST set, record_digest() appends one line per run to that file.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "mavtrack/eval/run.hpp"
#include "mavtrack/tracker/tracker.hpp"

namespace mavtrack::test {

/// FNV-1a over raw bytes.
class Digest {
 public:
  template <class T>
  void add(const T& v) {
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, &v, sizeof(T));
    for (unsigned char b : bytes) h_ = (h_ ^ b) * 1099511628211ull;
  }
  void add(const Eigen::Vector3d& v) {
    for (int i = 0; i < 3; ++i) add(v[i]);
  }
  void add(const Eigen::Matrix3d& m) {
    for (int i = 0; i < 9; ++i) add(m.data()[i]);
  }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 1469598103934665603ull;
};

inline std::uint64_t digest_of(const std::vector<Estimate>& estimates,
                               const std::vector<IntegrationDecision>& decisions,
                               const std::vector<ValidationResult>& validations) {
  Digest d;
  for (const Estimate& e : estimates) {
    d.add(e.t), d.add(e.p), d.add(e.v), d.add(e.cov_p), d.add(e.sigma), d.add(static_cast<int>(e.status));
    d.add(static_cast<int>(e.stream)), d.add(e.points), d.add(e.integration_s), d.add(e.confidence);
    d.add(e.failed_validations);
  }
  for (const IntegrationDecision& x : decisions) {
    d.add(x.t), d.add(static_cast<int>(x.stream)), d.add(x.integration_s), d.add(x.expected_points);
    d.add(x.distance), d.add(x.speed), d.add(x.density_reached), d.add(x.blur_limited);
  }
  for (const ValidationResult& v : validations) {
    d.add(v.t_begin), d.add(v.t_end), d.add(v.iou), d.add(v.dimensions_ok), d.add(v.oversized), d.add(v.valid);
    d.add(v.observed_voxels), d.add(v.expected_voxels), d.add(v.observed_extent), d.add(v.allowed_extent);
    d.add(v.observed_points), d.add(v.expected_points);
  }
  return d.value();
}

/// Appends "<test> <run> <estimates> <digest>" to $MAVTRACK_DIGEST (nothing when unset).
inline void record_digest(const std::vector<Estimate>& estimates, const std::vector<IntegrationDecision>& decisions,
                          const std::vector<ValidationResult>& validations) {
  const char* path = std::getenv("MAVTRACK_DIGEST");
  if (!path || !*path) return;
  static std::string last_test;
  static int run = 0;
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string test = info ? std::string(info->test_suite_name()) + "." + info->name() : "none";
  run = test == last_test ? run + 1 : 0;
  last_test = test;
  if (std::FILE* f = std::fopen(path, "a")) {
    std::fprintf(f, "%s#%d %zu %016llx\n", test.c_str(), run, estimates.size(),
                 static_cast<unsigned long long>(digest_of(estimates, decisions, validations)));
    std::fclose(f);
  }
}

/// `r`, its digest recorded.
inline EvalResult recorded(EvalResult r) {
  record_digest(r.estimates, r.decisions, r.validations);
  return r;
}

}  // namespace mavtrack::test
