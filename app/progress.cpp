#include "progress.h"

#include <unistd.h>

#include <cstdio>

#include "hdtrack/core/util/log.h"

namespace hdtrack::app {

Progress::Progress(std::string label, long total, std::string unit)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total),
      tty_(isatty(fileno(stderr)) != 0),
      enabled_(GetLogLevel() != LogLevel::Quiet && (tty_ || GetLogLevel() == LogLevel::Verbose)),
      start_(std::chrono::steady_clock::now()), last_draw_(start_) {}

Progress::~Progress() { Finish(); }

void Progress::Update(long done) {
  done_ = done;
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (tty_) {
    if (now - last_draw_ < std::chrono::milliseconds(200)) return;
    last_draw_ = now;
    Draw(done, false);
  } else if (total_ > 0) {
    const int decile = static_cast<int>(10 * done / total_);
    if (decile != last_decile_) {
      last_decile_ = decile;
      Draw(done, false);
    }
  }
}

void Progress::Finish() {
  if (finished_) return;
  finished_ = true;
  if (enabled_) Draw(done_, true);
}

void Progress::Draw(long done, bool final_line) {
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = seconds > 0 ? done / seconds : 0;
  char line[256];
  if (total_ > 0) {
    const double left = rate > 0 ? (total_ - done) / rate : 0;
    std::snprintf(line, sizeof line, "%s: %ld/%ld %s (%3.0f%%), %.1f %s/s, %s %.0f s", label_.c_str(), done, total_,
                  unit_.c_str(), 100.0 * done / total_, rate, unit_.c_str(), final_line ? "took" : "left",
                  final_line ? seconds : left);
  } else {
    std::snprintf(line, sizeof line, "%s: %ld %s, %.1f %s/s, %.0f s", label_.c_str(), done, unit_.c_str(), rate,
                  unit_.c_str(), seconds);
  }
  if (tty_)
    std::fprintf(stderr, "\r\033[K%s%s", line, final_line ? "\n" : "");
  else
    std::fprintf(stderr, "%s\n", line);
  std::fflush(stderr);
}

}  // namespace hdtrack::app
