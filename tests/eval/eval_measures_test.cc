// The kernels of `mocapforge eval` (inspect/eval_measures.h) on synthetic cases whose answers
// are known exactly, and the skeleton comparison's messages (inspect/eval.h).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "inspect/eval.h"
#include "inspect/eval_measures.h"

namespace mocapforge::inspect {
namespace {

Eigen::Quaterniond AboutAxis(double degrees, const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(degrees * M_PI / 180.0, axis.normalized()));
}

TEST(RotationAngle, IsTheAngleOfTheRelativeRotationInZeroToPi) {
  const Eigen::Quaterniond a = AboutAxis(40.0, {1, 2, 3});
  EXPECT_NEAR(RotationAngle(a, a * AboutAxis(30.0, {0, 0, 1})), M_PI / 6.0, 1e-12);
  EXPECT_NEAR(RotationAngle(a, a * AboutAxis(-170.0, {0, 1, 0})), 170.0 * M_PI / 180.0, 1e-12);
  // 200 degrees one way is 160 degrees the other; q and -q are the same rotation.
  EXPECT_NEAR(RotationAngle(a, a * AboutAxis(200.0, {1, 0, 0})), 160.0 * M_PI / 180.0, 1e-12);
  const Eigen::Quaterniond minus_a(-a.w(), -a.x(), -a.y(), -a.z());
  EXPECT_NEAR(RotationAngle(a, minus_a), 0.0, 1e-12);
  EXPECT_NEAR(RotationAngle(a, a * AboutAxis(180.0, {0, 1, 1})), M_PI, 1e-12);
}

// Three joints: 0 still, 1 turning 2 degrees per frame about z, 2 without rotation channels
// (turning, but excluded). At 60 fps: mean over joints 0 and 1 of (0, 120) deg/s = 60 deg/s.
TEST(JointAngleUpdate, MeanOverRotationJointsAndFramePairsTimesTheFrameRate) {
  features::LocalMotion local;
  local.frames = 5;
  local.joints = 3;
  local.fps = 60.0;
  const Eigen::Quaterniond base = AboutAxis(25.0, {0.3, 1, -0.2});
  for (int f = 0; f < local.frames; ++f) {
    local.rotation.push_back(base);
    local.rotation.push_back(AboutAxis(2.0 * f, {0, 0, 1}) * base);
    local.rotation.push_back(AboutAxis(7.0 * f, {1, 0, 0}));
    for (int j = 0; j < 3; ++j) local.translation.emplace_back(0, 0, 0);
  }
  const std::vector<std::uint8_t> rotate = {1, 1, 0};
  EvalSums sums;
  AddJointAngleUpdate(local, rotate, &sums);
  EXPECT_EQ(sums.angle_terms, 2 * 4);
  sums.frames = 5;
  EXPECT_NEAR(FiguresOf(sums).joint_angle_update_dps, 60.0, 1e-9);

  const std::vector<std::uint8_t> all = {1, 1, 1};
  EvalSums with_third;
  AddJointAngleUpdate(local, all, &with_third);
  EXPECT_NEAR(FiguresOf(with_third).joint_angle_update_dps, (0.0 + 120.0 + 420.0) / 3.0, 1e-9);
}

TEST(JointAngleUpdate, UndefinedWithoutAFramePair) {
  EvalSums sums;
  EXPECT_TRUE(std::isnan(FiguresOf(sums).joint_angle_update_dps));
  EXPECT_TRUE(std::isnan(FiguresOf(sums).foot_skating_mps));
}

// Four contact joints over 10 frames at 10 fps: the left heel slides at 0.3 m/s along x (and
// moves up and down, which does not count) and is down in frames 2..7; the left toe is still
// and down in every frame; the right foot is in the air. Interior frames use central
// differences, so the heel's horizontal speed is exactly 0.3 m/s wherever it is down.
TEST(FootFigures, SkatingDutyFactorsAndGaitShares) {
  const int frames = 10;
  const double fps = 10.0;
  std::vector<Eigen::Vector3d> feet;
  std::vector<float> contacts, gait;
  for (int f = 0; f < frames; ++f) {
    feet.emplace_back(0.03 * f, 0.1 + 0.05 * (f % 2), 0.0);  // left heel: 0.3 m/s in x
    feet.emplace_back(0.2, 0.02, 0.1);                        // left toe: still
    feet.emplace_back(1.0 - 0.1 * f, 0.5, 0.0);               // right heel: 1 m/s, in the air
    feet.emplace_back(1.0, 0.5, 0.0);
    const bool heel_down = f >= 2 && f <= 7;
    contacts.insert(contacts.end(), {heel_down ? 1.f : 0.f, 1.f, 0.f, 0.f});
    // Gait: walk in frames 0..5, jog in 6..7, stand in 8..9.
    const int g = f <= 5 ? 1 : (f <= 7 ? 2 : 0);
    for (int c = 0; c < 5; ++c) gait.push_back(c == g ? 0.8f : 0.05f);
  }
  EvalSums sums;
  AddFootFigures(feet, contacts, gait, frames, fps, &sums);
  const EvalFigures f = FiguresOf(sums);
  EXPECT_EQ(f.contact_samples, 6 + 10);
  EXPECT_NEAR(f.foot_skating_mps, 6 * 0.3 / 16.0, 1e-12);
  EXPECT_NEAR(f.duty_factor[0], 0.6, 1e-12);
  EXPECT_NEAR(f.duty_factor[1], 1.0, 1e-12);
  EXPECT_EQ(f.duty_factor[2], 0.0);
  EXPECT_NEAR(f.foot_duty_factor[0], 1.0, 1e-12);
  EXPECT_EQ(f.foot_duty_factor[1], 0.0);
  EXPECT_NEAR(f.gait_share[0], 0.2, 1e-12);
  EXPECT_NEAR(f.gait_share[1], 0.6, 1e-12);
  EXPECT_NEAR(f.gait_share[2], 0.2, 1e-12);
  EXPECT_EQ(f.gait_share[3], 0.0);
  EXPECT_EQ(f.frames, 10);
  EXPECT_NEAR(f.seconds, 1.0, 1e-12);
}

TEST(Penetration, MeanOverSamplesMaxAndShareBelow) {
  const std::vector<Eigen::Vector3d> points = {{0, 0.10, 0}, {0, -0.02, 0}, {0, 0.0, 0}, {0, -0.06, 0}, {0, 5, 0}};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> ground = {0.0, 0.0, 0.0, 0.0, nan};
  EvalSums sums;
  AddPenetration(points, ground, &sums);
  const EvalFigures f = FiguresOf(sums);
  EXPECT_NEAR(f.penetration_mean_m, 0.08 / 4.0, 1e-12);
  EXPECT_NEAR(f.penetration_max_m, 0.06, 1e-12);
  EXPECT_NEAR(f.penetration_share, 0.5, 1e-12);
  EXPECT_EQ(f.off_terrain_samples, 1);
}

TEST(EvalSums, PoolByAddingSums) {
  EvalSums a, b;
  a.angle_rate_sum = 3.0;
  a.angle_terms = 1;
  b.angle_rate_sum = 1.0;
  b.angle_terms = 3;
  a.depth_max = 0.01;
  b.depth_max = 0.03;
  a.Add(b);
  EXPECT_NEAR(FiguresOf(a).joint_angle_update_dps, 1.0 * 180.0 / M_PI, 1e-12);
  EXPECT_EQ(a.depth_max, 0.03);
}

TEST(SkeletonDifference, NamesMissingExtraAndReparentedJoints) {
  const SkeletonShape ref{{"Hips", "LeftUpLeg", "LeftFoot", "Spine"}, {-1, 0, 1, 0}};
  EXPECT_EQ(SkeletonDifference(ref, ref), "");
  const SkeletonShape renamed{{"Hips", "LeftUpLeg", "LeftAnkle", "Spine"}, {-1, 0, 1, 0}};
  EXPECT_EQ(SkeletonDifference(renamed, ref), "missing joints: LeftFoot; joints not in the reference: LeftAnkle");
  const SkeletonShape reparented{{"Hips", "LeftUpLeg", "LeftFoot", "Spine"}, {-1, 0, 0, 0}};
  EXPECT_EQ(SkeletonDifference(reparented, ref),
            "joints with another parent: LeftFoot (parent Hips, the reference's LeftUpLeg)");
  const SkeletonShape reordered{{"Hips", "Spine", "LeftUpLeg", "LeftFoot"}, {-1, 0, 0, 2}};
  EXPECT_EQ(SkeletonDifference(reordered, ref), "joint 1 is 'Spine', the reference's is 'LeftUpLeg'");
}

TEST(EvalOptions, CheckReportsEveryProblem) {
  EvalOptions o;
  o.terrain = "ground.xyz";
  o.terrain_cell_m = 0.0;
  const Status s = o.Check();
  EXPECT_EQ(s.kind(), ErrorKind::kConfig);
  EXPECT_NE(s.message().find("at least one MOTION.bvh"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("--terrain-cell"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("ground.xyz: expected a heightmap"), std::string::npos) << s.message();
  o = EvalOptions{};
  o.motion = {"a.bvh"};
  EXPECT_TRUE(o.Check().ok());
}

}  // namespace
}  // namespace mocapforge::inspect
