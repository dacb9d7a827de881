// `mocapforge render` (docs/render.md): one clip as a self-contained SVG page, what a user looks
// at to trust its labels and terrain. A top-down view (from +y: +x right, +z down the page) of
// the terrain variant under the clip as a height colour ramp, the root trajectory, facing arrows
// and the footstep contacts; a side view over time of the heel and toe soles against the terrain
// under them, contact intervals, gait bands and terrain segments.
// World metres and seconds in; SVG pixels out. RenderSvg and the helpers are pure functions on
// caller-owned data (thread-safe); LoadRenderClip reads the work directory (HDF5: callers
// serialise).
#pragma once

#include <Eigen/Core>
#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "formats/config.h"
#include "formats/status.h"

namespace mocapforge::inspect {

inline constexpr int kRenderContactJoints = 4;  // left heel, left toe, right heel, right toe

// A maximal run of frames [begin, end) in which one contact joint is down (value >= 0.5).
struct ContactRun {
  int joint = 0;  // 0 left heel, 1 left toe, 2 right heel, 3 right toe
  int begin = 0;
  int end = 0;
  bool operator==(const ContactRun&) const = default;
};
// The contact runs of contacts [frames * 4], by joint, then by begin frame.
std::vector<ContactRun> ContactRuns(std::span<const float> contacts, int frames);

// Ramer-Douglas-Peucker (Douglas and Peucker 1973): the indices of the points kept, in order,
// always the first and the last; every dropped point lies within `tolerance` of the segment
// between the kept points around it. Units are the caller's (render uses pixels).
std::vector<int> DecimatePolyline(std::span<const Eigen::Vector2d> points, double tolerance);

// Text for XML character data and attribute values: & < > " ' escaped; bytes that are not
// valid UTF-8 and control characters other than tab and newline (not allowed in XML 1.0)
// become '?'.
std::string EscapeXml(std::string_view text);

// Everything one render draws, per frame of a canonical clip (world metres, Y up).
struct RenderClip {
  std::string id;
  std::string source;     // the input BVH path
  std::string clip_file;  // WORK/clips/<id>.h5
  double fps = 60.0;
  int frames = 0;
  std::vector<Eigen::Vector2d> root_xz;    // [frames] root position on the ground plane
  std::vector<Eigen::Vector2d> facing_xz;  // [frames] unit facing direction
  std::vector<Eigen::Vector3d> joints;     // [frames * 4] contact joints, world position
  // Height of each joint above its sole (as the terrain stage takes it: the labels' planted
  // clearance, measured above y = 0, minus the flat floor height). The side view draws the
  // sole, joint y - sole_offset_m, which touches the terrain where the joint is in contact.
  std::array<double, 4> sole_offset_m{};
  std::vector<float> contacts;  // [frames * 4], as pipeline::ReadLabels gives them
  std::vector<float> gait;      // [frames * 5] stand, walk, jog, jump, crouch

  // Terrain of the chosen variant. mode "fit" or "flat" come from WORK/clips/<id>.terrain.h5;
  // "floor" means there is no terrain file: a plane at the clip's flat floor estimate.
  std::string terrain_mode = "floor";
  std::string terrain_file;  // empty for "floor"
  int variant = 0;
  int variants = 1;
  std::vector<double> feet_terrain_m;  // [frames * 4] terrain height under each contact joint
  // Top-down height map of the variant, [map_depth][map_width]; cell (ix, iz) centred at
  // (map_origin_x + ix * map_cell_m, map_origin_z + iz * map_cell_m); NaN = no terrain. Empty:
  // a plane at floor_m everywhere.
  int map_width = 0, map_depth = 0;
  double map_origin_x = 0.0, map_origin_z = 0.0, map_cell_m = 0.1;
  std::vector<float> map_heights;
  double floor_m = 0.0;
  struct Segment {
    int begin = 0, end = 0;  // row frames [begin, end)
    bool flat = false;
    std::string label;  // what the variant of this segment is, one short line
  };
  std::vector<Segment> segments;  // empty for "floor"

  // Sizes consistent (frames, per-frame arrays, map); a kInternal error says which is not.
  Status Check() const;
};

struct RenderOptions {
  double width_px = 1200.0;        // page width; the height follows from the layout
  double facing_interval_s = 0.5;  // a facing arrow every this many seconds, from frame 0
  double tolerance_px = 0.35;      // polyline decimation, pixels
  int max_map_cells = 160;         // map cells drawn along each side of the view, at most
  int height_levels = 24;          // colour steps of the height ramp
  Status Check() const;
};

// The SVG document (UTF-8, no external references). Element ids and classes, for tests and
// styling: #title, #topdown (#terrain-map with one rect per run of equal colour, #trajectory
// polyline, #facing with one path.facing per arrow, #contacts-topdown with one
// .contact-marker per contact run, #scale-bar, #axes, #height-legend), #sideview (#heights
// with polyline.sole / polyline.terrain, #contact-bars with one rect.contact-bar per run,
// #gait-bands with one rect.gait per run of the dominant class, #segments with one
// line.segment-boundary per boundary, #sideview-legend).
std::string RenderSvg(const RenderClip& clip, const RenderOptions& options);

// The facing-arrow frames: 0, step, 2 step, ... with step = max(1, round(interval * fps)).
std::vector<int> FacingFrames(int frames, double fps, double interval_s);

// Reads clip `id` of the work directory (config.output.work): the canonical clip, its labels,
// and its terrain variant `variant` (WORK/clips/<id>.terrain.h5; without that file, a flat
// floor and variant 0 only). Root frames as the feature stage computes them (sigma 1/3 s).
// Errors (kBadInput, exit code 3) name the file: no such clip (with the ids there are), no
// labels, a variant out of range.
Status LoadRenderClip(const formats::Config& config, const std::string& id, int variant, RenderClip* out);

// Clip ids of a work directory: from WORK/report.json, else the canonical clip files in
// WORK/clips; sorted.
std::vector<std::string> ListClipIds(const std::string& work_dir);

}  // namespace mocapforge::inspect
