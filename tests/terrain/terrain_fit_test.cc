// Tests of the terrain fitting kernels (terrain/terrain_fit.h) on hand-computed cases: the
// PFNN score (mean alignment, contact residual, free-foot and jump penalties), weights, top k
// with ties and misses, the linear RBF correction, subsets, foot samples from joints, patch
// sampling and option checks.
#include "terrain/terrain_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace mocapforge::terrain {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

FootSamples Small() {
  FootSamples f;
  f.contact_xz = {{0, 0}, {1, 0}, {2, 0}};
  f.contact_y = {1.0, 2.0, 3.0};
  f.free_xz = {{0, 1}};
  f.free_y = {2.0};
  f.airborne_xz = {{1, 1}};
  f.airborne_limit_y = {3.0};
  return f;
}

TEST(ScorePlacement, AlignsMeansAndAddsThePenalties) {
  // y - h = 0.5, 0.5, 1.0: offset = 2 - 4/3 = 2/3, residuals -1/6, -1/6, 1/3, mse = 1/18.
  // Free foot at 2.0 over terrain 1.5 + 2/3: 1/6 below, penalty 1/36. Jump limit 3.0 over
  // terrain 2.0 + 2/3: clear.
  const FootSamples f = Small();
  const std::vector<double> h = {0.5, 1.5, 2.0, 1.5, 2.0};
  FitOptions options;
  const PlacementScore s = ScorePlacement(f, h, options);
  EXPECT_NEAR(s.offset_y, 2.0 / 3.0, 1e-15);
  EXPECT_NEAR(s.contact_mse, 1.0 / 18.0, 1e-15);
  EXPECT_NEAR(s.free_penalty, 1.0 / 36.0, 1e-15);
  EXPECT_EQ(s.airborne_penalty, 0.0);
  EXPECT_NEAR(s.score, 1.0 / 18.0 + 1.0 / 36.0, 1e-15);
  // Jump penalty: limit 2.5 is 1/6 below the terrain.
  FootSamples jump = f;
  jump.airborne_limit_y = {2.5};
  options.free_weight = 0.0;
  options.airborne_weight = 2.0;
  const PlacementScore j = ScorePlacement(jump, h, options);
  EXPECT_NEAR(j.airborne_penalty, 1.0 / 36.0, 1e-15);
  EXPECT_NEAR(j.score, 1.0 / 18.0 + 2.0 / 36.0, 1e-15);
}

TEST(ScorePlacement, AMissingHeightRejectsThePlacement) {
  const FootSamples f = Small();
  EXPECT_EQ(ScorePlacement(f, std::vector<double>{0.5, kNaN, 2.0, 1.5, 2.0}, FitOptions()).score,
            kInf);
  EXPECT_EQ(ScorePlacement(f, std::vector<double>{0.5, 1.5, 2.0, kNaN, 2.0}, FitOptions()).score,
            kInf);
  EXPECT_EQ(ScorePlacement(f, std::vector<double>{0.5, 1.5, 2.0, 1.5, kNaN}, FitOptions()).score,
            kInf);
}

TEST(ScorePlacement, WeightsCountAsRepeatedPoints) {
  FootSamples weighted = Small();
  weighted.contact_w = {2.0, 1.0, 1.0};
  FootSamples repeated = Small();
  repeated.contact_xz = {{0, 0}, {0, 0}, {1, 0}, {2, 0}};
  repeated.contact_y = {1.0, 1.0, 2.0, 3.0};
  const std::vector<double> hw = {0.5, 1.5, 2.0, 1.5, 2.0};
  const std::vector<double> hr = {0.5, 0.5, 1.5, 2.0, 1.5, 2.0};
  const PlacementScore a = ScorePlacement(weighted, hw, FitOptions());
  const PlacementScore b = ScorePlacement(repeated, hr, FitOptions());
  EXPECT_NEAR(a.offset_y, b.offset_y, 1e-15);
  EXPECT_NEAR(a.contact_mse, b.contact_mse, 1e-15);
  EXPECT_NEAR(a.score, b.score, 1e-15);
}

TEST(ScorePlacements, ScoresEachRowOfHeights) {
  const FootSamples f = Small();
  const std::vector<double> h = {0.5, 1.5, 2.0, 1.5, 2.0,   // as above
                                 0.0, 1.0, 2.0, 0.0, 0.0};  // a perfect fit, offset 1
  std::vector<double> scores(2);
  ScorePlacements(f, h, FitOptions(), scores);
  EXPECT_NEAR(scores[0], 1.0 / 18.0 + 1.0 / 36.0, 1e-15);
  EXPECT_EQ(scores[1], 0.0);
}

TEST(TopK, OrdersByScoreThenIndexAndSkipsMisses) {
  const std::vector<double> scores = {3.0, 1.0, 2.0, 1.0, kNaN, kInf, 0.5};
  EXPECT_EQ(TopK(scores, 3), (std::vector<int>{6, 1, 3}));
  EXPECT_EQ(TopK(scores, 10), (std::vector<int>{6, 1, 3, 2, 0}));
  EXPECT_EQ(TopK(scores, 0), (std::vector<int>{}));
}

TEST(RbfCorrection, InterpolatesTheResiduals) {
  const std::vector<Eigen::Vector2d> xz = {{0, 0}, {1, 0}, {0, 2}, {3, 1}, {-1, -1}};
  const std::vector<double> r = {0.01, -0.02, 0.005, 0.0, 0.03};
  RbfOptions options;
  RbfCorrection c;
  ASSERT_TRUE(c.Fit(xz, r, options).ok());
  ASSERT_EQ(c.centres().size(), 5u);
  double sum_w = 0.0;
  for (double w : c.weights()) sum_w += w;
  EXPECT_NEAR(sum_w, 0.0, 1e-12);  // the side condition of the constant term
  for (std::size_t i = 0; i < xz.size(); ++i) EXPECT_NEAR(c.At(xz[i]), r[i], 1e-7);
  // Two points: linear along the segment between them (phi(r) = r).
  RbfCorrection two;
  ASSERT_TRUE(
      two.Fit(std::vector<Eigen::Vector2d>{{0, 0}, {2, 0}}, std::vector<double>{0.0, 0.02}, options)
          .ok());
  EXPECT_NEAR(two.At({1.0, 0.0}), 0.01, 1e-8);
  EXPECT_NEAR(two.At({0.5, 0.0}), 0.005, 1e-8);
  // A constant residual is a constant correction everywhere.
  RbfCorrection flat;
  ASSERT_TRUE(flat.Fit(xz, std::vector<double>(5, 0.02), options).ok());
  EXPECT_NEAR(flat.At({10.0, -7.0}), 0.02, 1e-9);
  // Nothing to correct: zero.
  RbfCorrection none;
  ASSERT_TRUE(none.Fit({}, {}, options).ok());
  EXPECT_EQ(none.At({1.0, 1.0}), 0.0);
  std::vector<double> h = {1.0};
  none.AddTo(std::vector<Eigen::Vector2d>{{1.0, 1.0}}, h);
  EXPECT_EQ(h[0], 1.0);
}

TEST(RbfCorrection, MergesCoincidentPoints) {
  // A planted foot: the same point three times with slightly different residuals, merged into
  // one centre with their mean; a point 1 mm away is its own centre.
  const std::vector<Eigen::Vector2d> xz = {{0, 0}, {0, 0}, {0.00001, 0}, {0.001, 0}, {1, 0}};
  const std::vector<double> r = {0.01, 0.02, 0.03, 0.0, -0.01};
  RbfCorrection c;
  ASSERT_TRUE(c.Fit(xz, r, RbfOptions()).ok());
  EXPECT_EQ(c.centres().size(), 3u);
  EXPECT_NEAR(c.At({0.0, 0.0}), 0.02, 1e-6);
  EXPECT_NEAR(c.At({0.001, 0.0}), 0.0, 1e-6);
  EXPECT_NEAR(c.At({1.0, 0.0}), -0.01, 1e-6);
  // Too many centres for max_centres: merged with a doubled distance until they fit.
  RbfOptions few;
  few.max_centres = 2;
  ASSERT_TRUE(c.Fit(xz, r, few).ok());
  EXPECT_LE(c.centres().size(), 2u);
}

TEST(RbfInterpolator, OneFactorisationForManyResidualSets) {
  const std::vector<Eigen::Vector2d> xz = {{0, 0}, {1, 0}, {0, 2}, {3, 1}};
  RbfInterpolator shared;
  ASSERT_TRUE(shared.Prepare(xz, RbfOptions()).ok());
  EXPECT_EQ(shared.point_count(), 4u);
  EXPECT_EQ(shared.centre_count(), 4u);
  for (const std::vector<double>& r :
       {std::vector<double>{0.01, 0.0, 0.0, 0.0}, std::vector<double>{-0.03, 0.02, 0.01, 0.0}}) {
    RbfCorrection a, b;
    ASSERT_TRUE(shared.Fit(r, &a).ok());
    ASSERT_TRUE(b.Fit(xz, r, RbfOptions()).ok());
    EXPECT_EQ(a.weights(), b.weights());
    EXPECT_EQ(a.constant(), b.constant());
  }
  RbfCorrection c;
  EXPECT_FALSE(shared.Fit(std::vector<double>{0.0, 0.0}, &c).ok());  // wrong count
}

TEST(CorrectVariant, PutsContactsOnTheGroundAndReportsPenetration) {
  FootSamples f = Small();
  f.free_y = {1.0};  // far below the terrain: 1.5 + 2/3 - 1.0
  const std::vector<double> h = {0.5, 1.5, 2.0, 1.5, 2.0};
  TerrainVariant v;
  v.score = ScorePlacement(f, h, FitOptions());
  v.offset_y = v.score.offset_y;
  RbfInterpolator rbf;
  ASSERT_TRUE(rbf.Prepare(f.contact_xz, RbfOptions()).ok());
  ASSERT_TRUE(CorrectVariant(f, h, rbf, &v).ok());
  EXPECT_LT(v.max_contact_error_m, 1e-6);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(h[i] + v.offset_y + v.correction.At(f.contact_xz[i]), f.contact_y[i], 1e-6);
  }
  EXPECT_EQ(v.penetrating_points, 1);
  const double expected = h[3] + v.offset_y + v.correction.At(f.free_xz[0]) - 1.0;
  EXPECT_NEAR(v.max_penetration_m, expected, 1e-12);
  EXPECT_GT(v.max_penetration_m, 1.0);
}

TEST(FootSamples, SubsetSpreadsPointsAndWeighsThem) {
  FootSamples f;
  // 3 footprints of 20 samples each (a planted foot), 30 free points along a line.
  for (int p = 0; p < 3; ++p) {
    for (int k = 0; k < 20; ++k) {
      f.contact_xz.emplace_back(p * 1.0 + 1e-4 * k, 0.0);
      f.contact_y.push_back(0.1 * p);
    }
  }
  for (int k = 0; k < 30; ++k) {
    f.free_xz.emplace_back(0.1 * k, 0.5);
    f.free_y.push_back(0.2);
  }
  ASSERT_TRUE(f.Check().ok());
  const FootSamples s = f.Subset(9);
  EXPECT_EQ(s.contact_xz.size(), 6u);  // 2/3 of 9
  EXPECT_EQ(s.free_xz.size(), 4u);     // at least 4 of a non-empty kind
  double contacts = 0.0, free = 0.0;
  for (double w : s.contact_w) contacts += w;
  for (double w : s.free_w) free += w;
  EXPECT_EQ(contacts, 60.0);
  EXPECT_EQ(free, 30.0);
  // Farthest points: every footprint is represented.
  int footprint_seen[3] = {0, 0, 0};
  for (const Eigen::Vector2d& p : s.contact_xz) ++footprint_seen[static_cast<int>(p.x() + 0.5)];
  for (int n : footprint_seen) EXPECT_GE(n, 1);
  ASSERT_TRUE(s.Check().ok());
  // Small enough: unchanged.
  const FootSamples all = f.Subset(1000);
  EXPECT_EQ(all.contact_xz.size(), 60u);
  EXPECT_TRUE(all.contact_w.empty());
}

TEST(FootSamples, CheckFindsMismatchesAndNaN) {
  FootSamples f = Small();
  f.contact_y.pop_back();
  EXPECT_EQ(f.Check().message(), "foot samples: xz and y arrays differ in size");
  FootSamples nan = Small();
  nan.free_xz[0].x() = kNaN;
  EXPECT_EQ(nan.Check().message(), "foot samples: a position is NaN or infinite");
  FootSamples weights = Small();
  weights.contact_w = {1.0, 0.0, 1.0};
  EXPECT_FALSE(weights.Check().ok());
}

TEST(FootSamplesFromJoints, ContactsAtTheirRunsLowestSoleAndJumpLimits) {
  // 8 frames, 4 joints at x = joint index, z = frame. Joint 0 is down in frames 0-2 (sole
  // heights 0.03, 0.01, 0.02 after a clearance of 0.05) and 6-7; the others never. Frames 3-5
  // are a flight.
  const int frames = 8;
  std::vector<Eigen::Vector3d> p(frames * 4);
  std::vector<float> contacts(frames * 4, 0.0f);
  const double y0[8] = {0.08, 0.06, 0.07, 0.5, 0.6, 0.5, 0.25, 0.25};
  for (int f = 0; f < frames; ++f) {
    for (int j = 0; j < 4; ++j) {
      p[static_cast<std::size_t>(f * 4 + j)] = Eigen::Vector3d(j, j == 0 ? y0[f] : 0.4, f);
    }
  }
  for (int f : {0, 1, 2, 6, 7}) contacts[static_cast<std::size_t>(f * 4)] = 1.0f;
  const std::array<double, 4> clearance = {0.05, 0.0, 0.0, 0.0};
  const std::vector<std::uint8_t> flight = {0, 0, 0, 1, 1, 1, 0, 0};
  FootSamples s;
  FootSamplesFromJoints(p, contacts, frames, 0, frames, clearance, flight, 1, &s);
  ASSERT_EQ(s.contact_xz.size(), 5u);
  EXPECT_NEAR(s.contact_y[0], 0.01, 1e-12);  // lowest sole of the first run
  EXPECT_NEAR(s.contact_y[1], 0.01, 1e-12);
  EXPECT_NEAR(s.contact_y[2], 0.01, 1e-12);
  EXPECT_NEAR(s.contact_y[3], 0.20, 1e-12);
  EXPECT_EQ(s.free_xz.size(), 8u * 4 - 5);
  // Airborne: frames 3-5, 4 joints each; the limit runs from 0.02 (frame 2) to 0.20 (frame 6).
  ASSERT_EQ(s.airborne_xz.size(), 12u);
  EXPECT_NEAR(s.airborne_limit_y[0], 0.02 + 0.25 * 0.18, 1e-12);
  EXPECT_NEAR(s.airborne_limit_y[4], 0.02 + 0.50 * 0.18, 1e-12);
  EXPECT_NEAR(s.airborne_limit_y[8], 0.02 + 0.75 * 0.18, 1e-12);
  EXPECT_EQ(s.airborne_xz[4], Eigen::Vector2d(0, 4));
  // Every other frame.
  FootSamplesFromJoints(p, contacts, frames, 0, frames, clearance, {}, 2, &s);
  EXPECT_EQ(s.contact_xz.size(), 3u);  // frames 0, 2 and 6
  EXPECT_TRUE(s.airborne_xz.empty());
}

TEST(SamplePatches, StaysInsideAndIsDeterministic) {
  const std::vector<SourceExtent> extents = {{0, 0, 10, 10}, {-5, -5, 15, 25}, {0, 0, 2, 2}};
  std::vector<Placement> a, b;
  ASSERT_TRUE(SamplePatches(extents, 500, 4.0, 9, &a).ok());
  ASSERT_TRUE(SamplePatches(extents, 500, 4.0, 9, &b).ok());
  EXPECT_EQ(a, b);
  const double margin = 4.0 / std::numbers::sqrt2;
  int per_source[3] = {0, 0, 0};
  for (const Placement& p : a) {
    const SourceExtent& e = extents[static_cast<std::size_t>(p.source)];
    ASSERT_GE(p.x, e.min_x + margin);
    ASSERT_LE(p.x, e.max_x - margin);
    ASSERT_GE(p.z, e.min_z + margin);
    ASSERT_LE(p.z, e.max_z - margin);
    ++per_source[p.source];
  }
  EXPECT_EQ(per_source[2], 0);  // too small for a 4 m patch
  // Areas 4.34^2 and 14.34 x 24.34: source 1 gets about 95%.
  EXPECT_GT(per_source[1], 430);
  std::vector<Placement> none;
  EXPECT_TRUE(SamplePatches(extents, 0, 4.0, 9, &none).ok());
  EXPECT_TRUE(none.empty());
  EXPECT_FALSE(SamplePatches(extents, 10, 40.0, 9, &none).ok());
  EXPECT_FALSE(SamplePatches(extents, 10, 0.0, 9, &none).ok());
}

TEST(SourceFromPatch, RotatesAboutYRightHanded) {
  // yaw = 90 deg turns patch +x to source -z and patch +z to source +x.
  const Placement p{0, 10.0, 20.0, std::numbers::pi / 2};
  std::vector<Eigen::Vector2d> out(2);
  SourceFromPatch(p, std::vector<Eigen::Vector2d>{{1, 0}, {0, 1}}, out);
  EXPECT_NEAR(out[0].x(), 10.0, 1e-12);
  EXPECT_NEAR(out[0].y(), 19.0, 1e-12);
  EXPECT_NEAR(out[1].x(), 11.0, 1e-12);
  EXPECT_NEAR(out[1].y(), 20.0, 1e-12);
}

TEST(FitOptions, CheckReportsEveryProblem) {
  FitOptions o;
  EXPECT_TRUE(o.Check().ok());
  o.k = 0;
  o.coarse_keep = -1;
  o.prefilter_keep_fraction = 0.0;
  o.rbf.merge_distance_m = 0.0;
  const Status s = o.Check();
  EXPECT_EQ(s.kind(), ErrorKind::kConfig);
  EXPECT_EQ(s.message(),
            "terrain fit options: k (variants) must be >= 1\n"
            "prefilter_keep_fraction must be in (0, 1]\ncoarse_keep must be >= k\n"
            "rbf.merge_distance_m must be > 0");
}

}  // namespace
}  // namespace mocapforge::terrain
