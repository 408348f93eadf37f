#pragma once
// Progress of long work: on a terminal a single line redrawn in place (done/total,
// rate, time left); when stderr is not a terminal it stays quiet except with
// --verbose, where it prints a plain line every 10 %.
#include <chrono>
#include <string>

namespace hdtrack::app {

class Progress {
 public:
  // total < 0 when unknown (no percentage or time left then).
  Progress(std::string label, long total, std::string unit = "frames");
  ~Progress();
  void Update(long done);
  void Finish();  // final line with the overall rate; idempotent

 private:
  void Draw(long done, bool final_line);
  std::string label_, unit_;
  long total_;
  long done_ = 0;
  bool tty_, enabled_, finished_ = false;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace hdtrack::app
