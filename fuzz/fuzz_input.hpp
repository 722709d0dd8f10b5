// Shared by the fuzz targets: the readers take file paths, so each input is written to a
// per-process temporary file; a PointSource is drained to its end through the input checks, and
// for some inputs on into a tracker, as `mavtrack track` does (track()). InputError is the expected
// outcome for bad input; any other exception escapes and aborts the run (a finding), and so does a
// point the checks lose: every point read must be either passed on or rejected.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include "mavtrack/core/error.hpp"
#include "mavtrack/core/point.hpp"
#include "mavtrack/tracker/guarded_tracker.hpp"

namespace mavtrack::fuzz {

class InputFile {
 public:
  explicit InputFile(const std::string& extension)
      : path_(dir() / ("mavtrack_fuzz_" + std::to_string(::getpid()) + "_" + std::to_string(counter()++) + extension)) {
  }
  ~InputFile() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  /// Replaces the file's content with the fuzz input.
  const std::filesystem::path& write(const std::uint8_t* data, std::size_t size) const {
    FILE* f = std::fopen(path_.c_str(), "wb");
    if (!f) std::abort();
    if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
    if (std::fclose(f) != 0) std::abort();
    return path_;
  }

 private:
  // A RAM disk when there is one: writing each input to a disk-backed /tmp is 7x slower.
  static std::filesystem::path dir() {
    std::error_code ec;
    if (std::filesystem::is_directory("/dev/shm", ec) && ::access("/dev/shm", W_OK) == 0) return "/dev/shm";
    return std::filesystem::temp_directory_path();
  }
  static int& counter() {
    static int n = 0;
    return n;
  }
  std::filesystem::path path_;
};

/// Feeds chunks through the input checks and, for one input in 64 (chosen by its size, so that an
/// input always takes the same path), on into a tracker (GuardedTracker); checks the accounting
/// at the end: processed + rejected = read. (A tracker costs the sanitizers more than most inputs
/// do: on every input it would slow the readers' fuzzing a hundredfold.)
class CheckedTracker {
 public:
  explicit CheckedTracker(std::size_t input_size) {
    if (input_size % 64 == 0) {
      tracker_.emplace(config());
      guarded_.emplace(*tracker_, config().input, Eigen::Vector3d(3, 0, 1));
    } else {
      guard_.emplace(config().input, PointGuard::Output{});
    }
  }
  void process(const PointChunk& chunk) {
    read_ += static_cast<std::int64_t>(chunk.points.size());
    if (guard_) return guard_->push(chunk);
    guarded_->process(chunk);
    guarded_->take_estimates();
    guarded_->take_validations();
    guarded_->take_decisions();
    guarded_->take_demotions();
  }
  void finish() {
    InputCounts c;
    if (guard_) {
      guard_->finish();
      c = guard_->counts();
    } else {
      guarded_->finish();
      c = guarded_->report().counts;
    }
    if (c.read != read_ || c.passed + c.rejected_total() != c.read) {
      std::fprintf(stderr, "input checks lost points: read %lld, counted %lld, processed %lld + rejected %lld\n",
                   static_cast<long long>(read_), static_cast<long long>(c.read), static_cast<long long>(c.passed),
                   static_cast<long long>(c.rejected_total()));
      std::abort();
    }
  }

 private:
  static TrackerConfig config() {
    TrackerConfig cfg;
    cfg.sensor.ground_z = 0.0;  // no ground survey: the points reach the tracker at once
    return cfg;
  }
  std::optional<PointGuard> guard_;
  std::optional<Tracker> tracker_;
  std::optional<GuardedTracker> guarded_;
  std::int64_t read_ = 0;
};

/// Reads `source` to its end (a stream that never ends is caught by the run's -timeout) and tracks
/// it through the input checks; a read error ends the stream there, as in `mavtrack track`.
inline std::uint64_t track(PointSource& source, std::size_t input_size) {
  CheckedTracker tracker(input_size);
  PointChunk chunk;
  std::uint64_t points = 0;
  try {
    while (source.next(chunk)) {
      points += chunk.points.size();
      tracker.process(chunk);
    }
  } catch (const InputError&) {
    tracker.finish();
    throw;
  }
  tracker.finish();
  return points;
}

}  // namespace mavtrack::fuzz
