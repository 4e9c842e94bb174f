#pragma once
// Progress output on stderr: an updating line on a terminal, a line every few seconds otherwise
// (logs of batch jobs stay readable).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace adf::app {

class ProgressLine {
 public:
  explicit ProgressLine(double log_interval_seconds = 10.0)
      : tty_(::isatty(STDERR_FILENO) != 0), interval_(log_interval_seconds), last_(Clock::now() - std::chrono::hours(1)) {}
  ~ProgressLine() { finish(); }

  void update(const std::string& text, bool force = false) {
    const auto now = Clock::now();
    if (tty_) {
      std::fprintf(stderr, "\r%s\033[K", text.c_str());
      std::fflush(stderr);
      open_ = true;
    } else if (force || std::chrono::duration<double>(now - last_).count() >= interval_) {
      std::fprintf(stderr, "%s\n", text.c_str());
      last_ = now;
    }
  }
  void finish() {
    if (open_) std::fprintf(stderr, "\n");
    open_ = false;
  }

 private:
  using Clock = std::chrono::steady_clock;
  bool tty_;
  bool open_ = false;
  double interval_;
  Clock::time_point last_;
};

inline std::string format_duration(double seconds) {
  char buf[32];
  const long s = static_cast<long>(seconds + 0.5);
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  else
    std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  return buf;
}

}  // namespace adf::app
