// `mocapforge inspect`: a summary of one BVH file (skeleton, counts, timing, extent, units
// guess) and its stable JSON form, documented in docs/cli.md. Thread-safe (pure functions).
#pragma once

#include <string>

#include <Eigen/Core>

#include "features/units.h"
#include "pipeline/raw_clip.h"

namespace mocapforge::inspect {

struct ClipSummary {
  std::string path;
  int joints = 0;
  int roots = 0;
  int end_sites = 0;
  std::size_t channels = 0;        // values per frame
  int joints_with_position_channels = 0;
  std::size_t frames = 0;
  double frame_time_s = 0.0;
  double fps = 0.0;
  double duration_s = 0.0;          // frames * frame_time
  Eigen::Vector3d bbox_min = Eigen::Vector3d::Zero();  // all joints, all frames, file units
  Eigen::Vector3d bbox_max = Eigen::Vector3d::Zero();
  features::StandingHeight height;  // file units
  features::UnitsGuess units;
};

// With a profile the standing height is measured from it (features/units.h), else from the
// body's extent.
ClipSummary Summarize(const pipeline::RawClip& clip, const features::Profile* profile = nullptr);

// The JSON object of docs/cli.md ("inspect --json"), as text, with a trailing newline.
// A non-empty `profile_toml` is included as "profile".
std::string SummaryToJson(const ClipSummary& summary, const features::Skeleton& skeleton,
                          const std::string& profile_toml = {});

// The human-readable report: the skeleton tree, then the figures.
std::string SummaryToText(const ClipSummary& summary, const features::Skeleton& skeleton);

}  // namespace mocapforge::inspect
