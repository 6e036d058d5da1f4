// Ctrl-C and SIGTERM for the long-running commands: the first signal sets a
// flag that the command's loop reads after every step or frame (so it stops
// within one step, cleanly, with exit code 130); a second one ends the process
// at once.
#pragma once

#include <signal.h>

#include <csignal>

namespace loopsim {

inline volatile std::sig_atomic_t g_interrupted = 0;

extern "C" inline void loopsim_on_interrupt(int) {
  g_interrupted = 1;
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

// Installs the handler for its lifetime.
struct InterruptGuard {
  struct sigaction old_int {}, old_term {};
  InterruptGuard() {
    g_interrupted = 0;
    struct sigaction sa {};
    sa.sa_handler = loopsim_on_interrupt;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
  }
  ~InterruptGuard() {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
  bool interrupted() const { return g_interrupted != 0; }
};

}  // namespace loopsim
