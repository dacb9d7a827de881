#include "inspect/eval_measures.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mocapforge::inspect {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Depths below this are rounding (a pose resampled by slerp moves by 1e-16 m), not penetration.
constexpr double kBelowTolerance_m = 1e-6;

double Ratio(double num, long den) { return den > 0 ? num / static_cast<double>(den) : kNaN; }

}  // namespace

void EvalSums::Add(const EvalSums& o) {
  clips += o.clips;
  frames += o.frames;
  seconds += o.seconds;
  angle_rate_sum += o.angle_rate_sum;
  angle_terms += o.angle_terms;
  skate_speed_sum += o.skate_speed_sum;
  contact_samples += o.contact_samples;
  depth_sum += o.depth_sum;
  depth_max = std::max(depth_max, o.depth_max);
  depth_samples += o.depth_samples;
  below_samples += o.below_samples;
  off_terrain_samples += o.off_terrain_samples;
  for (std::size_t k = 0; k < contact_frames.size(); ++k) contact_frames[k] += o.contact_frames[k];
  for (std::size_t k = 0; k < foot_down_frames.size(); ++k) foot_down_frames[k] += o.foot_down_frames[k];
  for (std::size_t k = 0; k < gait_frames.size(); ++k) gait_frames[k] += o.gait_frames[k];
}

EvalFigures FiguresOf(const EvalSums& s) {
  EvalFigures f;
  f.clips = s.clips;
  f.frames = s.frames;
  f.seconds = s.seconds;
  f.joint_angle_update_dps = Ratio(s.angle_rate_sum, s.angle_terms) * (180.0 / M_PI);
  f.foot_skating_mps = Ratio(s.skate_speed_sum, s.contact_samples);
  f.contact_samples = s.contact_samples;
  f.penetration_mean_m = Ratio(s.depth_sum, s.depth_samples);
  f.penetration_max_m = s.depth_samples > 0 ? s.depth_max : kNaN;
  f.penetration_share = Ratio(static_cast<double>(s.below_samples), s.depth_samples);
  f.off_terrain_samples = s.off_terrain_samples;
  for (std::size_t k = 0; k < f.duty_factor.size(); ++k) {
    f.duty_factor[k] = Ratio(static_cast<double>(s.contact_frames[k]), s.frames);
  }
  for (std::size_t k = 0; k < f.foot_duty_factor.size(); ++k) {
    f.foot_duty_factor[k] = Ratio(static_cast<double>(s.foot_down_frames[k]), s.frames);
  }
  for (std::size_t k = 0; k < f.gait_share.size(); ++k) {
    f.gait_share[k] = Ratio(static_cast<double>(s.gait_frames[k]), s.frames);
  }
  return f;
}

double RotationAngle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond d = a.conjugate() * b;
  // 2 atan2(|v|, |w|): the smaller of the two angles q and -q stand for, in [0, pi].
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

void AddJointAngleUpdate(const features::LocalMotion& local, std::span<const std::uint8_t> rotate,
                         EvalSums* sums) {
  for (int j = 0; j < local.joints; ++j) {
    if (rotate[static_cast<std::size_t>(j)] == 0) continue;
    for (int f = 0; f + 1 < local.frames; ++f) {
      const Eigen::Quaterniond& a = local.rotation[local.index(f, j)];
      const Eigen::Quaterniond& b = local.rotation[local.index(f + 1, j)];
      sums->angle_rate_sum += RotationAngle(a.normalized(), b.normalized()) * local.fps;
      ++sums->angle_terms;
    }
  }
}

void AddFootFigures(std::span<const Eigen::Vector3d> feet, std::span<const float> contacts,
                    std::span<const float> gait, int frames, double fps, EvalSums* sums) {
  constexpr int kJ = features::kContactJoints;
  // Horizontal speed: the same central differences as the contact labels, on xz only.
  std::vector<Eigen::Vector3d> ground_plane(feet.begin(), feet.end());
  for (Eigen::Vector3d& p : ground_plane) p.y() = 0.0;
  std::vector<double> speed;
  features::JointSpeeds(ground_plane, frames, fps, &speed);
  for (int f = 0; f < frames; ++f) {
    const std::size_t row = static_cast<std::size_t>(f) * kJ;
    for (int k = 0; k < kJ; ++k) {
      if (contacts[row + static_cast<std::size_t>(k)] < 0.5f) continue;
      sums->skate_speed_sum += speed[row + static_cast<std::size_t>(k)];
      ++sums->contact_samples;
      ++sums->contact_frames[static_cast<std::size_t>(k)];
    }
    for (int side = 0; side < 2; ++side) {
      const std::size_t heel = row + static_cast<std::size_t>(2 * side);
      if (contacts[heel] >= 0.5f || contacts[heel + 1] >= 0.5f) ++sums->foot_down_frames[static_cast<std::size_t>(side)];
    }
    const int g = features::DominantGait(gait.subspan(static_cast<std::size_t>(f) * features::kGaitClasses,
                                                      features::kGaitClasses));
    ++sums->gait_frames[static_cast<std::size_t>(g)];
  }
  ++sums->clips;
  sums->frames += frames;
  sums->seconds += frames / fps;
}

void AddPenetration(std::span<const Eigen::Vector3d> points, std::span<const double> ground,
                    EvalSums* sums) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (std::isnan(ground[i])) {
      ++sums->off_terrain_samples;
      continue;
    }
    const double depth = std::max(0.0, ground[i] - points[i].y());
    sums->depth_sum += depth;
    sums->depth_max = std::max(sums->depth_max, depth);
    sums->below_samples += depth > kBelowTolerance_m;
    ++sums->depth_samples;
  }
}

}  // namespace mocapforge::inspect
