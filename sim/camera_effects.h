#pragma once

// What a real camera does to the light the ray tracer computes, for
// rendered data that looks like other cameras' (domain randomisation):
// lens (defocus, vignetting), sensor (signal-dependent shot noise), image
// processing (white balance) and compression (JPEG). RenderView applies the
// linear-light ones (RenderOptions); the dataset generator the JPEG round
// trip. Each is off at its neutral value and then leaves the image as is.
//
// Linear images are CV_32FC3 in RGB order (the renderer's Color), values
// ~[0, 1]; 8-bit images are BGR.
//
//   Defocus      disc (pillbox) kernel of radius r px, the cells on the rim
//                weighted by the share of the cell inside the disc
//                (4 x 4 supersampled), normalised to sum 1; borders replicated.
//                A disc of r <= 0.5 lies within one pixel: no blur.
//   Vignetting   gain(p) = 1 - v * (|p - c| / R)^2, c the principal point, R
//                its distance to the farthest image corner: 1 at c, 1 - v in
//                that corner (v in [0, 1)).
//   White bal.   channel c times gains[c] (RGB): the camera's white point off
//                the light's.
//   Shot noise   photon counting: x + sqrt(k * max(x, 0)) * N(0, 1) per
//                channel, so the variance grows with the signal (k = 1 /
//                photons at linear 1; 1/1000 at a 1000-photon full well).
//                Normals hashed from (seed, pixel, channel): independent of
//                threads.
//   JPEG         encode at quality q (1..100, 4:2:0 chroma as libjpeg does)
//                and decode again; same size and type.

#include <cstdint>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace org::sim {

// The normalised defocus kernel of radius r > 0 (CV_32F, (2 ceil(r) + 1)^2).
cv::Mat DiscKernel(double radius_px);
// Blurs a linear image with DiscKernel(radius_px); radius <= 0.5: unchanged.
void ApplyDefocus(double radius_px, cv::Mat* linear);
// The vignetting gain at pixel p.
float VignettingGain(const Eigen::Vector2d& p, const Eigen::Vector2d& centre, double corner_distance, double strength);
// Distance from `centre` to the farthest corner of a width x height image.
double FarthestCornerDistance(const Eigen::Vector2d& centre, int width, int height);
void ApplyVignetting(double strength, const Eigen::Vector2d& centre, cv::Mat* linear);
void ApplyWhiteBalance(const Eigen::Vector3f& gains_rgb, cv::Mat* linear);
void AddShotNoise(double k, uint64_t seed, cv::Mat* linear);
// JPEG encode + decode of an 8-bit image at `quality` in 1..100.
cv::Mat JpegRoundTrip(const cv::Mat& image, int quality);

}  // namespace org::sim
