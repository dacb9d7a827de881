// `mocapforge view` (docs/view.md): one clip of the work directory as a self-contained HTML page
// that plays it in 3D (skeleton, terrain variant, contacts, trajectory samples) over a timeline
// (gait, contacts, phase). World metres, seconds and canonical frames in; the page carries the
// data as base64 quantised arrays inside a JSON <script>, drawn by its own JS on a 2D canvas.
// LoadViewClip reads HDF5 (callers serialise); the encoders and MakeViewPage are pure functions
// on caller-owned data (thread-safe).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "formats/config.h"
#include "formats/status.h"
#include "inspect/render.h"

namespace mocapforge::inspect {

// Everything one viewer page shows. `render` holds what LoadRenderClip loads (root path and
// facing, contacts, the labels' gait, terrain variant and segments); the rest adds the pose.
struct ViewClip {
  RenderClip render;
  // The drawn joints: the hips and every joint below them (features::FeatureJoints), in joint
  // order. parents index this list (-1: none); side 0 centre, 1 left, 2 right (below the left
  // or right hip or shoulder).
  std::vector<std::string> joint_names;
  std::vector<int> parents;
  std::vector<int> side;
  std::array<int, 4> contact_joints{};   // left heel, left toe, right heel, right toe (in the list)
  std::vector<Eigen::Vector3f> positions;  // [frames * joints] world positions, metres
  std::vector<double> phase;               // [frames] cycles [0, 1), the labels'
  std::string gait_source = "auto";        // the labels' gait_source ("auto", "gait-file", ...)
  std::vector<float> auto_gait;  // [frames * 5] the automatic labels when gait_source != "auto"
  int trajectory_step = 10;      // frames between the 12 trajectory samples (fps / 6)

  int joints() const { return static_cast<int>(joint_names.size()); }
  // Sizes consistent; a kInternal error says which is not.
  Status Check() const;
};

struct ViewOptions {
  int max_map_cells = 160;    // terrain cells kept along each side of the page's height map
  double map_margin_m = 4.0;  // terrain kept around the clip's box of joint positions
  Status Check() const;
};

// Reads clip `id` of the work directory as LoadRenderClip does (same errors, kBadInput), plus
// its pose and phase. An id with no clip file is a usage error (kConfig, exit code 2) naming
// the clips there are.
Status LoadViewClip(const formats::Config& config, const std::string& id, int variant, ViewClip* out);

// The page: UTF-8 HTML, no external reference. Ids for tests: canvas#view, canvas#timeline,
// pre#errors (every script error), #status (written when paused: data-frame, data-ready,
// data-nonbg, data-pixels and data-hash of the 3D canvas, data-rect its box on the page,
// data-timeline-nonbg, data-contacts bits and data-lit joints lit, data-samples trajectory samples
// and data-bones bones drawn, data-cells terrain quads, data-draw-ms), #play, #speed, #scrub,
// #counter. `#frame=N` opens it paused at frame N (`&dist=M&yaw=DEG&pitch=DEG` set the camera).
std::string MakeViewPage(const ViewClip& clip, const ViewOptions& options);

// The JSON object the page reads (documented in docs/view.md).
std::string ViewDataJson(const ViewClip& clip, const ViewOptions& options);

// Standard base64 (RFC 4648, with '=' padding).
std::string EncodeBase64(std::span<const std::uint8_t> bytes);

// Each value mapped linearly from [lo, hi] to [-32767, 32767] (clamped; NaN -> 0), as
// little-endian int16 bytes. The page decodes v = lo + (q + 32767) * (hi - lo) / 65534. A range
// with hi <= lo is taken as [lo, lo + 1].
std::vector<std::uint8_t> QuantiseInt16(std::span<const float> values, float lo, float hi);

// A file:// URL of `path` (made absolute), bytes other than unreserved ones and '/' as %XX.
std::string FileUrl(const std::string& path);

}  // namespace mocapforge::inspect
