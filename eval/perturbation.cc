#include "eval/perturbation.h"

#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/seed_mix.h"

namespace org::eval {
namespace {

// Magnitude uniform in [lo, hi] with a random sign.
double SignedBand(double lo, double hi, double u_magnitude, double u_sign) {
  const double magnitude = lo + (hi - lo) * u_magnitude;
  return u_sign < 0.5 ? -magnitude : magnitude;
}

enum Stream : uint64_t { kTranslationMagnitude = 1, kTranslationSign, kRotationMagnitude, kRotationSign, kBlur };

}  // namespace

bool PerturbationOptions::Check(std::string* why) const {
  if (!(odom_noise_translation >= 0 && odom_noise_translation_min >= 0 &&
        odom_noise_translation_min <= odom_noise_translation)) {
    *why = "odometry translation noise: need 0 <= min <= max";
    return false;
  }
  if (odom_noise_translation >= 1) {
    *why = "odometry translation noise must be < 1 (a relative error of the step)";
    return false;
  }
  if (!(odom_noise_rotation >= 0 && odom_noise_rotation_min >= 0 && odom_noise_rotation_min <= odom_noise_rotation)) {
    *why = "odometry rotation noise: need 0 <= min <= max (rad)";
    return false;
  }
  if (motion_blur_kernel < 0 || motion_blur_kernel > 101) {
    *why = "motion blur kernel size must be in 0..101";
    return false;
  }
  return true;
}

std::string PerturbationOptions::Describe() const {
  std::string out;
  char buf[160];
  if (HasOdometryNoise()) {
    std::snprintf(buf, sizeof(buf), "odom-noise t=[%g,%g] r=[%g,%g]rad", odom_noise_translation_min,
                  odom_noise_translation, odom_noise_rotation_min, odom_noise_rotation);
    out += buf;
  }
  if (HasBlur()) {
    std::snprintf(buf, sizeof(buf), "%smotion-blur k=%d", out.empty() ? "" : " ", motion_blur_kernel);
    out += buf;
  }
  return out.empty() ? "none" : out;
}

double HashUniform(uint64_t seed, uint64_t key, uint64_t stream) {
  const uint64_t h = MixSeed(MixSeed(MixSeed(seed) ^ key) ^ (stream * 0xD6E8FEB86659FD93ull));
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);  // 53 bits
}

OdometryNoise DrawOdometryNoise(const PerturbationOptions& options, uint64_t key) {
  OdometryNoise noise;
  if (options.odom_noise_translation > 0) {
    noise.translation_factor =
        SignedBand(options.odom_noise_translation_min, options.odom_noise_translation,
                   HashUniform(options.seed, key, kTranslationMagnitude), HashUniform(options.seed, key, kTranslationSign));
  }
  if (options.odom_noise_rotation > 0) {
    noise.yaw_offset = SignedBand(options.odom_noise_rotation_min, options.odom_noise_rotation,
                                  HashUniform(options.seed, key, kRotationMagnitude), HashUniform(options.seed, key, kRotationSign));
  }
  return noise;
}

Rigid3 PerturbOdometry(const Rigid3& odom_from_base_s, const Rigid3& odom_from_base_t,
                       const PerturbationOptions& options, uint64_t key) {
  if (!options.HasOdometryNoise()) return odom_from_base_t;
  const OdometryNoise noise = DrawOdometryNoise(options, key);
  const Rigid3 s_from_t = odom_from_base_s.Inverse() * odom_from_base_t;
  const Eigen::Quaterniond yaw_error(Eigen::AngleAxisd(noise.yaw_offset, Eigen::Vector3d::UnitZ()));
  const Rigid3 perturbed(yaw_error * s_from_t.rotation, (1.0 + noise.translation_factor) * s_from_t.translation);
  return odom_from_base_s * perturbed;
}

cv::Mat MotionBlurKernel(int k, double theta) {
  ORG_CHECK_GE(k, 1) << "motion blur kernel size";
  cv::Mat kernel = cv::Mat::zeros(k, k, CV_32F);
  const double c = (k - 1) / 2.0;
  const double half = (k - 1) / 2.0;
  const int samples = 8 * k + 1;
  const double dx = std::cos(theta), dy = std::sin(theta);
  for (int i = 0; i < samples; ++i) {
    const double s = samples == 1 ? 0.0 : -half + 2.0 * half * i / (samples - 1);
    const double x = c + s * dx, y = c + s * dy;
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    const double fx = x - x0, fy = y - y0;
    for (int yy = 0; yy <= 1; ++yy) {
      for (int xx = 0; xx <= 1; ++xx) {
        const int px = x0 + xx, py = y0 + yy;
        if (px < 0 || py < 0 || px >= k || py >= k) continue;
        kernel.at<float>(py, px) += static_cast<float>((xx ? fx : 1 - fx) * (yy ? fy : 1 - fy));
      }
    }
  }
  kernel /= cv::sum(kernel)[0];
  return kernel;
}

double MotionBlurDirection(const PerturbationOptions& options, uint64_t key) {
  return M_PI * HashUniform(options.seed, key, kBlur);
}

cv::Mat ApplyMotionBlur(const cv::Mat& image, const PerturbationOptions& options, uint64_t key) {
  if (!options.HasBlur()) return image.clone();
  const cv::Mat kernel = MotionBlurKernel(options.motion_blur_kernel, MotionBlurDirection(options, key));
  cv::Mat out;
  cv::filter2D(image, out, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  return out;
}

}  // namespace org::eval
