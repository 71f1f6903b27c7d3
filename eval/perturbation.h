#pragma once

// Robustness perturbations of the paper's sec. 4.6 (tables "motion blur" and
// "noise on the robot motion"), applied to the detector's inputs at test time.
//
// Odometry noise, per frame pair (s earlier, t current): the base's step
// delta = inv(odom_from_base_s) * odom_from_base_t is perturbed as
//   translation' = (1 + e_t) * translation,   yaw' = yaw + e_r,
// with |e_t| uniform in [translation_min, translation] and |e_r| uniform in
// [rotation_min, rotation] (rad), each with a random sign — the paper's
// "[-5%, 0] u [0, 5%]" is (min 0, max 0.05), "[-0.011, -0.007] u [0.007,
// 0.011]" is (0.007, 0.011). The perturbed pose of t is
// odom_from_base_s * delta'. Pairing itself uses the true poses.
//
// Motion blur: a k x k point spread function, a line of length k through the
// kernel centre at a random direction theta in [0, pi) (the paper's random
// direction in 0..+-180 deg: a line kernel is symmetric under theta + pi),
// splatted bilinearly and normalised to sum 1, convolved with the image
// (reflected borders).
//
// Everything is deterministic: the random numbers are a hash (splitmix64) of
// the seed and a caller-given key (e.g. the frame's index in the split), so
// a run is reproducible and independent of the processing order.

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "core/rigid3.h"

namespace org::eval {

struct PerturbationOptions {
  double odom_noise_translation = 0;      // max |e_t|, relative to the step (0.05 = 5%)
  double odom_noise_translation_min = 0;  // min |e_t|
  double odom_noise_rotation = 0;         // max |e_r|, rad per frame pair
  double odom_noise_rotation_min = 0;     // min |e_r|
  int motion_blur_kernel = 0;             // k; 0 or 1 = no blur
  uint64_t seed = 1;
  bool Check(std::string* why) const;
  bool HasOdometryNoise() const { return odom_noise_translation > 0 || odom_noise_rotation > 0; }
  bool HasBlur() const { return motion_blur_kernel > 1; }
  // "odom-noise t=0.05 r=0.011 blur k=5" style, "none" when nothing is applied.
  std::string Describe() const;
};

// Uniform in [0, 1) from (seed, key, stream): a pure function.
double HashUniform(uint64_t seed, uint64_t key, uint64_t stream);

struct OdometryNoise {
  double translation_factor = 0;  // e_t
  double yaw_offset = 0;          // e_r (rad)
};
OdometryNoise DrawOdometryNoise(const PerturbationOptions& options, uint64_t key);

// The perturbed pose of frame t (see above).
Rigid3 PerturbOdometry(const Rigid3& odom_from_base_s, const Rigid3& odom_from_base_t,
                       const PerturbationOptions& options, uint64_t key);

// The k x k line kernel at direction theta (rad), CV_32F, sum 1.
cv::Mat MotionBlurKernel(int k, double theta);
// The blur direction used for `key`, in [0, pi).
double MotionBlurDirection(const PerturbationOptions& options, uint64_t key);
// The image blurred with options.motion_blur_kernel at the key's direction
// (a copy of the input when no blur is set).
cv::Mat ApplyMotionBlur(const cv::Mat& image, const PerturbationOptions& options, uint64_t key);

}  // namespace org::eval
