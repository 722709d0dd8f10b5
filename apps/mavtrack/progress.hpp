// Progress reporting: a bar on a terminal, one line per second otherwise (logs, CI). Without a
// known total (a recording whose length its header does not give) the seconds done are shown,
// with the rate.
#pragma once

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace mavtrack::cli {

class Progress {
 public:
  Progress(std::string label, double total) : label_(std::move(label)), total_(total), tty_(isatty(STDOUT_FILENO)) {}

  void update(double done) {
    const auto now = std::chrono::steady_clock::now();
    const double since = std::chrono::duration<double>(now - last_).count();
    if (tty_ && total_ <= 0) {
      if (since < 0.1) return;
      std::printf("\r%s: %.1f s (%s)", label_.c_str(), done, rate(done, now).c_str());
      std::fflush(stdout);
      drawn_ = true;
    } else if (tty_) {
      if (since < 0.1) return;
      const double f = total_ > 0 ? std::min(1.0, done / total_) : 0.0;
      const int w = 30, n = static_cast<int>(f * w);
      std::printf("\r%s [%s%s] %5.1f%%", label_.c_str(), std::string(n, '#').c_str(), std::string(w - n, ' ').c_str(),
                  100 * f);
      std::fflush(stdout);
      drawn_ = true;
    } else {
      if (since < 1.0) return;
      if (total_ > 0)
        std::printf("%s: %.1f / %.1f s\n", label_.c_str(), done, total_);
      else
        std::printf("%s: %.1f s (%s)\n", label_.c_str(), done, rate(done, now).c_str());
      std::fflush(stdout);
    }
    last_ = now;
  }

  void done() {
    if (drawn_ && total_ > 0) std::printf("\r%s [%s] 100.0%%\n", label_.c_str(), std::string(30, '#').c_str());
    if (drawn_ && total_ <= 0) std::printf("\n");
    std::fflush(stdout);
  }

 private:
  // Without a total: how fast the work goes, in seconds done per second of wall time.
  std::string rate(double done, std::chrono::steady_clock::time_point now) const {
    const double wall = std::chrono::duration<double>(now - start_).count();
    char s[48];
    std::snprintf(s, sizeof s, "%.1f s/s", wall > 0 ? done / wall : 0.0);
    return s;
  }

  std::string label_;
  double total_;
  bool tty_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_ = start_;
};

}  // namespace mavtrack::cli
