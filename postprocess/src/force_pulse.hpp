// The contact pulse of a force history, as the 2D and the 3D report's impact summaries give it:
// its peak and the first and last samples in contact (private to the postprocess library).
#pragma once

#include <span>

namespace fdem::postprocess {

inline constexpr double kContactThreshold = 1e-3;  // of the peak force: in contact

struct ForcePulse {
  double peak = 0;       // the largest magnitude
  double peak_time = 0;  // of its first sample (the first sample's time when all are 0)
  double start = -1;     // first and last samples above kContactThreshold of the peak; −1: none
  double end = -1;
  bool ongoing_at_end = false;  // the last sample is still above it
};

// magnitude[i] is the force's magnitude at time[i] (the same number of samples, at least one).
inline ForcePulse forcePulse(std::span<const double> time, std::span<const double> magnitude) {
  ForcePulse p;
  p.peak_time = time.front();
  for (std::size_t i = 0; i < time.size(); ++i)
    if (magnitude[i] > p.peak) {
      p.peak = magnitude[i];
      p.peak_time = time[i];
    }
  for (std::size_t i = 0; i < time.size(); ++i)
    if (p.peak > 0 && magnitude[i] > kContactThreshold * p.peak) {
      if (p.start < 0) p.start = time[i];
      p.end = time[i];
    }
  p.ongoing_at_end = p.peak > 0 && magnitude.back() > kContactThreshold * p.peak;
  return p;
}

}  // namespace fdem::postprocess
