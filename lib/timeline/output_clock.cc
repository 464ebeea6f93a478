#include "timeline/output_clock.h"

namespace miketalk {

int64_t frameStartNs(int64_t k, int fps_n, int fps_d) {
  if (fps_n <= 0 || k <= 0) return 0;
  return static_cast<int64_t>(static_cast<__int128>(k) * fps_d * 1000000000 / fps_n);
}

int64_t framesStartingBefore(int64_t duration_ns, int fps_n, int fps_d) {
  if (duration_ns <= 0 || fps_n <= 0 || fps_d <= 0) return 0;
  // Smallest k with frameStartNs(k) >= duration, i.e. ceil(duration * n / (d * 1e9)),
  // checked against the floor formula so the two can never disagree.
  __int128 den = static_cast<__int128>(fps_d) * 1000000000;
  int64_t k = static_cast<int64_t>((static_cast<__int128>(duration_ns) * fps_n + den - 1) / den);
  while (k > 0 && frameStartNs(k - 1, fps_n, fps_d) >= duration_ns) --k;
  while (frameStartNs(k, fps_n, fps_d) < duration_ns) ++k;
  return k;
}

int64_t samplesToNs(int64_t samples, int rate) {
  if (rate <= 0 || samples <= 0) return 0;
  return static_cast<int64_t>(static_cast<__int128>(samples) * 1000000000 / rate);
}

void OutputClock::reset() { *this = OutputClock(); }

int64_t OutputClock::begin(int64_t in_start_ns, int64_t tolerance_ns) {
  if (!started_) {
    started_ = true;
    run_in_start_ = in_start_ns < 0 ? 0 : in_start_ns;
    run_out_start_ = run_in_start_;
    return run_out_start_;
  }
  int64_t in = in_start_ns < 0 ? in_end_ : in_start_ns;
  int64_t gap = in - in_end_;
  if (gap <= tolerance_ns) gap = 0;  // contiguous (or overlapping) input
  run_in_start_ = in_end_ + gap;
  run_out_start_ = out_end_ + gap;
  return run_out_start_;
}

void OutputClock::end(int64_t in_ns, int64_t out_ns) {
  in_end_ = run_in_start_ + in_ns;
  out_end_ = run_out_start_ + out_ns;
}

}  // namespace miketalk
