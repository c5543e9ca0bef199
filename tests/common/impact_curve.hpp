// What the 3D ball-on-block tests record of an impact: the first and last step with a contact
// force, and the force-indentation curve as means over fixed windows (the penalty contact rings
// at its own high frequency, so single steps are not compared with Hertz).
#pragma once

#include <vector>

namespace fdem::test {

class ImpactCurve {
 public:
  struct Sample {
    double force;  // N, the window's mean contact force on the ball
    double delta;  // m, its mean indentation: the ball centre's descent since the first touch
  };
  explicit ImpactCurve(double window) : window_(window) {}

  // After a step of dt that ended at `time`: the contact force of its pass and the ball centre's
  // height before and after it. The forces of a step act from its start, x_n.
  void record(double time, double dt, double force, double z_before, double z_after) {
    if (force != 0.0) {
      if (t_first < 0.0) {
        t_first = time - dt;
        z_touch_ = z_before;
      }
      t_last = time;
    }
    if (t_first < 0.0) return;
    force_sum_ += force;
    delta_sum_ += z_touch_ - z_after;
    ++samples_;
    if (time - window_start_ >= window_) {
      curve.push_back({force_sum_ / samples_, delta_sum_ / samples_});
      force_sum_ = delta_sum_ = 0.0;
      samples_ = 0;
      window_start_ = time;
    }
  }

  std::vector<Sample> curve;
  double t_first = -1.0;  // s, start of the first step with a force; -1: none yet
  double t_last = -1.0;   // s, end of the last step with a force

 private:
  double window_;
  double z_touch_ = 0.0, force_sum_ = 0.0, delta_sum_ = 0.0, window_start_ = 0.0;
  int samples_ = 0;
};

}  // namespace fdem::test
