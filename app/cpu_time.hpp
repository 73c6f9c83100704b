#pragma once
// CPU time of a thread: the view's and the engine thread's measurements (--bench-view), and the
// probes' CPU in results.json (a member's thread, whatever the other members are doing).
#include <ctime>

namespace granbend {

/// The CPU time on `clock` (a thread's CPU clock) in milliseconds; `fallback` when it cannot be
/// read (the thread has ended).
inline double cpu_clock_ms(clockid_t clock, double fallback = 0.0) {
  timespec t{};
  if (clock_gettime(clock, &t) != 0) return fallback;
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

/// The calling thread's CPU time in milliseconds.
inline double thread_cpu_ms() { return cpu_clock_ms(CLOCK_THREAD_CPUTIME_ID); }

}  // namespace granbend
