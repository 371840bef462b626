// Progress of a long run on stderr: on a terminal a one-line bar with rate and ETA, redrawn at
// most a few times a second; in a log (not a terminal) a plain line every 5% of the run, or,
// when the length is not known, at most once a minute, so that a log holds no redraws.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

#include <unistd.h>

namespace chute {

class ProgressBar {
public:
  // total = 0: the length is not known in advance (a sweep); the bar shows elapsed time only.
  // `terminal` defaults to whether `out` (stderr) is one.
  ProgressBar(std::int64_t total, bool enabled, std::FILE* out = stderr)
      : ProgressBar(total, enabled, out, isatty(fileno(out)) == 1) {}
  ProgressBar(std::int64_t total, bool enabled, std::FILE* out, bool terminal)
      : total_(total), enabled_(enabled), terminal_(terminal), out_(out) {}
  std::int64_t total() const { return total_; }

  void update(std::int64_t done, const std::string& note) {
    if (!enabled_)
      return;
    const auto now = Clock::now();
    const bool final = total_ > 0 ? done >= total_ : note == "done";
    const double frac =
        total_ > 0 ? std::min(1.0, static_cast<double>(done) / static_cast<double>(total_)) : 1.0;
    if (!final && !due(now, frac))
      return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const char* lead = terminal_ ? "\r" : "";
    const char* tail = terminal_ && !final ? " " : "\n";
    if (total_ <= 0) {
      std::fprintf(out_, "%s%s  elapsed %s%s", lead, note.c_str(), clock(elapsed).c_str(), tail);
    } else {
      const double eta = frac > 0 ? elapsed * (1.0 - frac) / frac : 0.0;
      constexpr int width = 30;
      std::string bar(static_cast<std::size_t>(frac * width), '#');
      bar.resize(width, '.');
      std::fprintf(out_, "%s[%s] %5.1f%%  %s  elapsed %s  eta %s%s", lead, bar.c_str(),
                   100.0 * frac, note.c_str(), clock(elapsed).c_str(), clock(eta).c_str(), tail);
    }
    std::fflush(out_);
  }

private:
  using Clock = std::chrono::steady_clock;
  static constexpr double kLogStep = 0.05; // a log line every 5% of a run of known length

  bool due(Clock::time_point now, double frac) {
    if (terminal_)
      return now - last_ >= std::chrono::milliseconds(250);
    if (total_ <= 0)
      return now - last_ >= std::chrono::minutes(1);
    if (frac < nextLogged_)
      return false;
    while (nextLogged_ <= frac)
      nextLogged_ += kLogStep;
    return true;
  }
  static std::string clock(double s) {
    const long t = static_cast<long>(s);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
    return buf;
  }
  std::int64_t total_;
  bool enabled_, terminal_;
  std::FILE* out_;
  double nextLogged_ = kLogStep;
  Clock::time_point start_ = Clock::now();
  Clock::time_point last_{};
};

} // namespace chute
