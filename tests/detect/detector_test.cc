#include "detect/detector.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "detect/frame_pairing.h"

namespace org::detect {
namespace {

BoxGeometry Geometry(int tracked, float confidence) {
  BoxGeometry g;
  g.num_points = tracked;
  g.num_tracked = tracked;
  g.confidence = confidence;
  return g;
}

TEST(Detector, RoutesLowConfidenceAndPointlessBoxesToAR) {
  const double tau = 0.1;
  EXPECT_EQ(RouteBox(Geometry(5, 0.5f), true, ScoringVariant::kAGRPlusAR, tau), ScoredBy::kAGR);
  EXPECT_EQ(RouteBox(Geometry(5, 0.05f), true, ScoringVariant::kAGRPlusAR, tau), ScoredBy::kAR);
  EXPECT_EQ(RouteBox(Geometry(0, 0.0f), true, ScoringVariant::kAGRPlusAR, tau), ScoredBy::kAR);
  EXPECT_EQ(RouteBox(Geometry(5, 0.5f), false, ScoringVariant::kAGRPlusAR, tau), ScoredBy::kAR);
  // AGR alone ignores the confidence but still needs geometry; AR never uses it.
  EXPECT_EQ(RouteBox(Geometry(5, 0.05f), true, ScoringVariant::kAGR, tau), ScoredBy::kAGR);
  EXPECT_EQ(RouteBox(Geometry(0, 0.0f), true, ScoringVariant::kAGRNoDeviationAngle, tau), ScoredBy::kAR);
  EXPECT_EQ(RouteBox(Geometry(5, 0.5f), true, ScoringVariant::kAR, tau), ScoredBy::kAR);
}

TEST(Detector, VariantNames) {
  for (ScoringVariant v : {ScoringVariant::kAR, ScoringVariant::kAGR, ScoringVariant::kAGRNoHomographyError,
                           ScoringVariant::kAGRNoDeviationAngle, ScoringVariant::kAGRPlusAR}) {
    EXPECT_EQ(ScoringVariantFromString(ScoringVariantToString(v)), v);
  }
  EXPECT_THROW(ScoringVariantFromString("ARG"), UsageError);
  EXPECT_EQ(GeometryForestOf(ScoringVariant::kAGRPlusAR), kForestAGR);
  EXPECT_EQ(GeometryForestOf(ScoringVariant::kAGRNoHomographyError), kForestAGRNoHomographyError);
}

TEST(Detector, OptionsCheck) {
  DetectorOptions options;
  std::string why;
  EXPECT_TRUE(options.Check(&why)) << why;
  options.working_width = 10;
  EXPECT_FALSE(options.Check(&why));
  options = DetectorOptions();
  options.pairing.min_travel_m = 0;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("min_travel"), std::string::npos);
}

TEST(FramePairing, MostRecentFrameFarEnough) {
  std::vector<Rigid3> poses;
  for (int i = 0; i < 20; ++i) poses.push_back(PlanarPose(0.01 * i, 0, 0));
  PairingOptions options;
  options.min_travel_m = 0.045;  // 5 steps of 0.01 m, clear of rounding
  EXPECT_FALSE(PairFrame(poses, 0, options));
  EXPECT_FALSE(PairFrame(poses, 4, options));
  EXPECT_EQ(PairFrame(poses, 5, options), 0u);
  EXPECT_EQ(PairFrame(poses, 12, options), 7u);
  options.max_lookback_frames = 3;
  EXPECT_FALSE(PairFrame(poses, 12, options));
  EXPECT_EQ(TravelDirection(poses[12], poses[7]), 1);
  EXPECT_EQ(TravelDirection(poses[7], poses[12]), -1);
  // Standing still: no partner.
  const std::vector<Rigid3> still(10, PlanarPose(1, 1, 0.3));
  for (const auto& p : PairSequence(still, PairingOptions())) EXPECT_FALSE(p);
}

}  // namespace
}  // namespace org::detect
