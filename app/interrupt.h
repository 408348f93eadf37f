#pragma once
// SIGINT / SIGTERM for the frame-by-frame commands (track, segment, synth): the
// handler only sets a flag; the frame loop checks it between frames, so the frame
// in progress is finished and every output is closed under its final name. The
// command then exits with kInterruptedExit. (SIGKILL cannot be caught: the outputs'
// .partial files, flushed after every frame, keep what was finished.)
namespace hdtrack::app {

inline constexpr int kInterruptedExit = 130;  // 128 + SIGINT, the shell's convention

// Installs the handlers for its lifetime (clearing any earlier interruption).
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  void (*previous_int_)(int);
  void (*previous_term_)(int);
};

// True once SIGINT or SIGTERM arrived under a guard.
bool Interrupted();

}  // namespace hdtrack::app
