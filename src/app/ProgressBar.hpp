// A one-line progress bar with rate and ETA on stderr, redrawn at most a few times a second.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace chute {

class ProgressBar {
public:
  // total = 0: the length is not known in advance (a sweep); the bar shows elapsed time only.
  ProgressBar(std::int64_t total, bool enabled) : total_(total), enabled_(enabled) {}
  std::int64_t total() const { return total_; }

  void update(std::int64_t done, const std::string& note) {
    if (!enabled_)
      return;
    const auto now = Clock::now();
    const bool final = total_ > 0 ? done >= total_ : note == "done";
    if (!final && now - last_ < std::chrono::milliseconds(250))
      return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    if (total_ <= 0) {
      std::fprintf(stderr, "\r%s  elapsed %s ", note.c_str(), clock(elapsed).c_str());
      if (final)
        std::fprintf(stderr, "\n");
      std::fflush(stderr);
      return;
    }
    const double frac = total_ > 0 ? static_cast<double>(done) / static_cast<double>(total_) : 1.0;
    const double eta = frac > 0 ? elapsed * (1.0 - frac) / frac : 0.0;
    constexpr int width = 30;
    const int filled = static_cast<int>(frac * width);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(width, '.');
    std::fprintf(stderr, "\r[%s] %5.1f%%  %s  elapsed %s  eta %s ", bar.c_str(), 100.0 * frac,
                 note.c_str(), clock(elapsed).c_str(), clock(eta).c_str());
    if (final)
      std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

private:
  using Clock = std::chrono::steady_clock;
  static std::string clock(double s) {
    const long t = static_cast<long>(s);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
    return buf;
  }
  std::int64_t total_;
  bool enabled_;
  Clock::time_point start_ = Clock::now();
  Clock::time_point last_{};
};

} // namespace chute
