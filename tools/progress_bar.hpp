// Progress of a long build on stderr: on a terminal a bar redrawn in place
// with the stage, percentage, elapsed time and ETA; otherwise (a log, a
// pipe) a plain line at each tenth of a stage, at most one a second, and
// one when the stage ends; silent when disabled (-q).
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

namespace dp::tools {

class ProgressBar {
public:
  // prefix: the program's name; tty: draw a bar (isatty), else plain lines.
  ProgressBar(std::string prefix, bool enabled, bool tty);
  // Reports fraction in [0, 1] of stage; a new stage name starts a new line.
  void update(const char* stage, double fraction);
  // True when stderr is a terminal (and TERM is not "dumb").
  static bool stderr_is_terminal();

private:
  using Clock = std::chrono::steady_clock;
  void draw(double fraction, bool final);
  std::string prefix_, stage_;
  bool enabled_, tty_;
  Clock::time_point stage_start_{}, last_draw_{};
  int last_tenth_ = -1;
  bool finished_ = false; // the stage's "done" is drawn once, however often 100% is reported
};

// "1:05" for 65 s, "12 s" under a minute.
std::string format_duration(double seconds);

} // namespace dp::tools
