#include "progress_bar.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <unistd.h>

namespace dp::tools {

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) return "?";
  char text[32];
  if (seconds < 60.0) std::snprintf(text, sizeof text, "%.0f s", seconds);
  else std::snprintf(text, sizeof text, "%d:%02d", int(seconds) / 60, int(seconds) % 60);
  return text;
}

ProgressBar::ProgressBar(std::string prefix, bool enabled, bool tty)
    : prefix_(std::move(prefix)), enabled_(enabled), tty_(tty) {}

bool ProgressBar::stderr_is_terminal() {
  const char* term = std::getenv("TERM");
  return ::isatty(STDERR_FILENO) == 1 && !(term && std::strcmp(term, "dumb") == 0);
}

void ProgressBar::update(const char* stage, double fraction) {
  if (!enabled_) return;
  if (stage_ != stage) {
    stage_ = stage;
    stage_start_ = Clock::now();
    last_draw_ = {};
    last_tenth_ = -1;
    finished_ = false;
  }
  const bool final = fraction >= 1.0;
  if (finished_) return;
  finished_ = final;
  const Clock::time_point now = Clock::now();
  if (tty_) {
    // About ten redraws a second, whatever the caller's rate.
    if (!final && now - last_draw_ < std::chrono::milliseconds(100)) return;
  } else {
    const int tenth = int(fraction * 10.0);
    if (!final && (tenth == last_tenth_ || now - last_draw_ < std::chrono::seconds(1))) return;
    last_tenth_ = tenth;
  }
  last_draw_ = now;
  draw(fraction, final);
}

void ProgressBar::draw(double fraction, bool final) {
  const double elapsed = std::chrono::duration<double>(Clock::now() - stage_start_).count();
  const double eta = fraction > 0.0 ? elapsed / fraction * (1.0 - fraction) : NAN;
  const int percent = int(std::floor(fraction * 100.0));
  std::string tail = final ? "done in " + format_duration(elapsed)
                           : format_duration(elapsed) + ", ETA " + (fraction > 0.01 ? format_duration(eta) : "?");
  if (tty_) {
    constexpr int k_width = 30;
    const int filled = int(fraction * k_width);
    std::string bar(std::size_t(filled), '#');
    bar.append(std::size_t(k_width - filled), '.');
    std::fprintf(stderr, "\r%s: %-8s [%s] %3d%%  %s\033[K%s", prefix_.c_str(), stage_.c_str(), bar.c_str(), percent,
                 tail.c_str(), final ? "\n" : "");
  } else {
    std::fprintf(stderr, "%s: %s %d%% (%s)\n", prefix_.c_str(), stage_.c_str(), percent, tail.c_str());
  }
  std::fflush(stderr);
}

} // namespace dp::tools
