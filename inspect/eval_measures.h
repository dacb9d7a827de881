// The figures of `mocapforge eval` (docs/eval.md) for one canonical clip, as sums that pool
// over clips: the MCS-T paper's average joint angle update per second, foot skating,
// penetration of the ground, contact duty factors and gait shares. Canonical space (Y up,
// metres, seconds, the clip's canonical frame rate). Pure kernels on value types: thread-safe.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "features/contacts.h"
#include "features/gait.h"
#include "features/kinematics.h"

namespace mocapforge::inspect {

// Sums over clips; EvalFigures turns them into means. Every member starts at 0.
struct EvalSums {
  int clips = 0;
  long frames = 0;
  double seconds = 0.0;            // sum of frames / fps
  // Joint angle update: sum over rotation joints and consecutive frame pairs of the angle of
  // q_t^-1 q_{t+1} (rad) times fps, and the number of (joint, pair) terms.
  double angle_rate_sum = 0.0;     // rad/s
  long angle_terms = 0;
  // Foot skating: sum of the horizontal speeds of contact joints at frames in contact.
  double skate_speed_sum = 0.0;    // m/s
  long contact_samples = 0;
  // Penetration: per foot point and frame, depth = max(0, ground - y).
  double depth_sum = 0.0;          // m
  double depth_max = 0.0;          // m
  long depth_samples = 0;          // foot point samples with a ground below them
  long below_samples = 0;          // ... of which more than 1 um below the ground
  long off_terrain_samples = 0;    // foot point samples with no ground under them (NaN)
  std::array<long, features::kContactJoints> contact_frames{};  // per contact joint
  std::array<long, 2> foot_down_frames{};                       // left, right: heel or toe
  std::array<long, features::kGaitClasses> gait_frames{};       // dominant class per frame

  void Add(const EvalSums& other);
};

struct EvalFigures {
  int clips = 0;
  long frames = 0;
  double seconds = 0.0;
  double joint_angle_update_dps = 0.0;  // degrees per second; NaN without a frame pair
  double foot_skating_mps = 0.0;        // NaN without a contact
  long contact_samples = 0;
  double penetration_mean_m = 0.0;      // over every foot point sample (zeros included)
  double penetration_max_m = 0.0;
  double penetration_share = 0.0;       // share of samples below the ground
  long off_terrain_samples = 0;
  std::array<double, features::kContactJoints> duty_factor{};  // per contact joint
  std::array<double, 2> foot_duty_factor{};                    // left, right foot
  std::array<double, features::kGaitClasses> gait_share{};
};
EvalFigures FiguresOf(const EvalSums& sums);

// Angle of the rotation a^-1 b in [0, pi] (radians), robust near 0 and pi.
double RotationAngle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

// Adds the joint angle update of `local` (parent_from_joint rotations) over the joints with
// rotate[j] != 0 (BVH joints with rotation channels) to sums->angle_rate_sum and angle_terms.
void AddJointAngleUpdate(const features::LocalMotion& local, std::span<const std::uint8_t> rotate,
                         EvalSums* sums);

// Adds foot skating, duty factors and gait shares. feet: [frames * 4] world positions of the
// contact joints (left heel, left toe, right heel, right toe); contacts: [frames * 4], 0/1;
// gait: [frames * 5].
void AddFootFigures(std::span<const Eigen::Vector3d> feet, std::span<const float> contacts,
                    std::span<const float> gait, int frames, double fps, EvalSums* sums);

// Adds penetration: points [frames * P] (foot points per frame), ground [frames * P] (the
// ground height under each point, NaN where there is none).
void AddPenetration(std::span<const Eigen::Vector3d> points, std::span<const double> ground,
                    EvalSums* sums);

}  // namespace mocapforge::inspect
