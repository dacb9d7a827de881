// Loading a clip for the render from the work directory (docs/render.md): the canonical clip,
// its labels and terrain variant, as a RenderClip. HDF5 reads: callers serialise.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "features/gait.h"
#include "features/root_frame.h"
#include "features/rows.h"
#include "formats/h5_file.h"
#include "inspect/render.h"
#include "inspect/render_svg.h"
#include "pipeline/clip_files.h"

namespace mocapforge::inspect {
using svg::Num;

std::vector<std::string> ListClipIds(const std::string& work_dir) {
  namespace fs = std::filesystem;
  std::vector<std::string> ids;
  {
    std::ifstream in(work_dir + "/report.json");
    if (in) {
      std::stringstream buf;
      buf << in.rdbuf();
      const nlohmann::json report = nlohmann::json::parse(buf.str(), nullptr, false);
      if (report.is_object() && report.contains("clips") && report["clips"].is_array()) {
        for (const nlohmann::json& clip : report["clips"]) {
          if (clip.is_object() && clip.contains("id") && clip["id"].is_string() &&
              fs::exists(pipeline::ClipPath(work_dir, clip["id"].get<std::string>()))) {
            ids.push_back(clip["id"].get<std::string>());
          }
        }
      }
    }
  }
  if (ids.empty()) {
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(work_dir + "/clips", ec)) {
      const std::string name = e.path().filename().string();
      if (name.size() <= 3 || name.substr(name.size() - 3) != ".h5") continue;
      const std::string stem = name.substr(0, name.size() - 3);
      bool stage_file = false;
      for (const char* suffix : {".labels", ".features", ".terrain"}) {
        const std::string sfx = suffix;
        if (stem.size() > sfx.size() && stem.compare(stem.size() - sfx.size(), sfx.size(), sfx) == 0) stage_file = true;
      }
      if (!stage_file) ids.push_back(stem);
    }
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

namespace {

std::string JoinIds(const std::vector<std::string>& ids) {
  if (ids.empty()) return "none";
  std::string out;
  const std::size_t shown = std::min<std::size_t>(ids.size(), 20);
  for (std::size_t i = 0; i < shown; ++i) out += (i ? ", " : "") + ids[i];
  if (shown < ids.size()) out += ", ... (" + std::to_string(ids.size()) + " in all)";
  return out;
}

std::string BaseName(const std::string& path) { return std::filesystem::path(path).filename().string(); }

// A reader's error as kBadInput that names `path` (once).
Status BadInputAt(const std::string& path, const Status& s) {
  return Status::Error(ErrorKind::kBadInput,
                       s.message().find(path) == std::string::npos ? path + ": " + s.message() : s.message());
}

// The canonical clip and its labels, checked against each other.
Status ReadClipAndLabels(const std::string& work, const std::string& id, pipeline::CanonicalClip* clip,
                         pipeline::ClipLabels* labels) {
  namespace fs = std::filesystem;
  const std::string clip_path = pipeline::ClipPath(work, id);
  const bool plausible = !id.empty() && id.find('/') == std::string::npos && id != "." && id != "..";
  if (!plausible || !fs::exists(clip_path)) {
    return Status::Error(ErrorKind::kBadInput, clip_path + ": no clip '" + id + "' in the work directory " + work +
                                                   " (clips: " + JoinIds(ListClipIds(work)) +
                                                   "; run mocapforge build first if none)");
  }
  if (Status s = pipeline::ReadClip(clip_path, clip); !s.ok()) return BadInputAt(clip_path, s);
  const int frames = clip->frames();
  if (frames < 1) return Status::Error(ErrorKind::kBadInput, clip_path + ": the clip has no frames");

  const std::string labels_path = pipeline::LabelsPath(work, id);
  if (!fs::exists(labels_path)) {
    return Status::Error(ErrorKind::kBadInput,
                         labels_path + ": no labels for clip '" + id + "' (run mocapforge label CONFIG first)");
  }
  if (Status s = pipeline::ReadLabels(labels_path, labels); !s.ok()) return BadInputAt(labels_path, s);
  if (labels->frames != frames || labels->contacts.size() != static_cast<std::size_t>(frames) * 4 ||
      labels->gait.size() != static_cast<std::size_t>(frames) * features::kGaitClasses) {
    return Status::Error(ErrorKind::kBadInput, labels_path + ": " + std::to_string(labels->frames) +
                                                   " frames of labels for a clip of " + std::to_string(frames) +
                                                   " frames (stale: run mocapforge label CONFIG)");
  }
  return Status::Ok();
}

// Root trajectory, facing, contact joints, floor, contacts and gait of the clip.
void FillMotion(const pipeline::CanonicalClip& clip, pipeline::ClipLabels* labels, RenderClip* out) {
  RenderClip& r = *out;
  const int frames = clip.frames();
  features::RootFrames root;
  features::ComputeRootFramesFor(clip.global, clip.profile, clip.fps, 1.0 / 3.0, &root);
  r.root_xz.resize(static_cast<std::size_t>(frames));
  r.facing_xz.resize(static_cast<std::size_t>(frames));
  r.joints.resize(static_cast<std::size_t>(frames) * 4);
  const std::array<int, 4> contact_joints = clip.profile.contact_joints();
  for (int f = 0; f < frames; ++f) {
    const std::size_t u = static_cast<std::size_t>(f);
    r.root_xz[u] = {root.position[u].x(), root.position[u].z()};
    r.facing_xz[u] = root.facing[u];
    for (int j = 0; j < 4; ++j) {
      r.joints[u * 4 + static_cast<std::size_t>(j)] =
          clip.global.position[clip.global.index(f, contact_joints[static_cast<std::size_t>(j)])];
    }
  }
  r.floor_m = features::FlatFloorHeight(clip.global, clip.skeleton, clip.profile);
  r.contacts = std::move(labels->contacts);
  r.gait = std::move(labels->gait);
}

// The sole offsets from the labels file's planted clearance (0 when it has none).
void ReadSoleOffsets(const std::string& labels_path, RenderClip* r) {
  std::unique_ptr<formats::H5Reader> reader;
  std::vector<double> clearance;
  std::vector<std::uint64_t> dims;
  if (formats::H5Reader::Open(labels_path, &reader).ok() && reader->Exists("/diagnostics/planted_clearance_m") &&
      reader->ReadFloat64("/diagnostics/planted_clearance_m", &clearance, &dims).ok() && clearance.size() == 4) {
    for (int j = 0; j < 4; ++j) {
      const double v = clearance[static_cast<std::size_t>(j)];
      r->sole_offset_m[static_cast<std::size_t>(j)] = std::isfinite(v) ? v - r->floor_m : 0.0;
    }
  }
}

// The label of segment k in `variant`: its patch, placement, score and residuals.
std::string SegmentLabel(const pipeline::ClipTerrain& terrain, std::size_t k, int variant) {
  const pipeline::ClipTerrain::Segment& seg = terrain.segments[k];
  const int sv = std::min(variant, std::max(seg.variants, 1) - 1);
  std::string label;
  if (k < terrain.variant_info.size() && static_cast<std::size_t>(sv) < terrain.variant_info[k].size()) {
    const pipeline::ClipTerrain::VariantInfo& info = terrain.variant_info[k][static_cast<std::size_t>(sv)];
    if (info.source < 0) {
      label = "plane at " + Num(info.offset_y, 3) + " m";
    } else {
      const std::string name = static_cast<std::size_t>(info.source) < terrain.source_names.size()
                                   ? BaseName(terrain.source_names[static_cast<std::size_t>(info.source)])
                                   : "source " + std::to_string(info.source);
      label = name + " at x " + Num(info.x, 2) + ", z " + Num(info.z, 2) + " m, yaw " +
              Num(info.yaw * 180.0 / 3.14159265358979323846, 0) + "\u00b0, height offset " + Num(info.offset_y, 3) +
              " m, score " + Num(std::sqrt(std::max(info.score, 0.0)) * 1000.0, 1) + " mm rms";
    }
    label += "; contact error after correction " + Num(info.contact_error_m * 1000.0, 1) +
             " mm, deepest free foot below it " + Num(info.penetration_m * 1000.0, 1) + " mm";
  } else {
    label = seg.flat ? "flat" : "fitted";
  }
  if (sv != variant) label += " (has " + std::to_string(seg.variants) + ", shows its last)";
  return label;
}

// Variant `variant` of the clip's terrain file: the heights under the feet, the map, the floor
// and the segments.
Status FillTerrain(const std::string& terrain_path, const std::string& id, int variant, RenderClip* out) {
  RenderClip& r = *out;
  const int frames = r.frames;
  pipeline::ClipTerrain terrain;
  if (Status s = pipeline::ReadClipTerrain(terrain_path, &terrain); !s.ok()) return BadInputAt(terrain_path, s);
  const int V = std::max(terrain.variants, 1);
  if (variant < 0 || variant >= V) {
    return Status::Error(ErrorKind::kBadInput, terrain_path + ": --variant " + std::to_string(variant) +
                                                   " is out of range: clip '" + id + "' has " + std::to_string(V) +
                                                   " terrain variant" + (V == 1 ? "" : "s") + " (0.." +
                                                   std::to_string(V - 1) + ")");
  }
  const std::size_t F = static_cast<std::size_t>(frames), v = static_cast<std::size_t>(variant);
  if (terrain.frames != frames || terrain.feet_heights.size() != static_cast<std::size_t>(V) * F * 4) {
    return Status::Error(ErrorKind::kBadInput, terrain_path + ": terrain of " + std::to_string(terrain.frames) +
                                                   " frames for a clip of " + std::to_string(frames) +
                                                   " frames (stale: run mocapforge terrain CONFIG)");
  }
  r.terrain_mode = terrain.mode;
  r.terrain_file = terrain_path;
  r.variant = variant;
  r.variants = V;
  r.feet_terrain_m.assign(terrain.feet_heights.begin() + static_cast<std::ptrdiff_t>(v * F * 4),
                          terrain.feet_heights.begin() + static_cast<std::ptrdiff_t>((v + 1) * F * 4));
  const std::size_t cells = static_cast<std::size_t>(std::max(terrain.map_width, 0)) *
                            static_cast<std::size_t>(std::max(terrain.map_depth, 0));
  if (cells > 0 && terrain.map_heights.size() == static_cast<std::size_t>(V) * cells && terrain.map_cell_m > 0.0) {
    r.map_width = terrain.map_width;
    r.map_depth = terrain.map_depth;
    r.map_origin_x = terrain.map_origin_x;
    r.map_origin_z = terrain.map_origin_z;
    r.map_cell_m = terrain.map_cell_m;
    r.map_heights.assign(terrain.map_heights.begin() + static_cast<std::ptrdiff_t>(v * cells),
                         terrain.map_heights.begin() + static_cast<std::ptrdiff_t>((v + 1) * cells));
  }
  // Without a map (flat mode), the plane is the terrain under the feet.
  double sum = 0.0;
  int n = 0;
  for (double h : r.feet_terrain_m) {
    if (std::isfinite(h)) {
      sum += h;
      ++n;
    }
  }
  if (n > 0) r.floor_m = sum / n;
  for (std::size_t k = 0; k < terrain.segments.size(); ++k) {
    const pipeline::ClipTerrain::Segment& seg = terrain.segments[k];
    RenderClip::Segment out_seg;
    out_seg.begin = std::clamp(seg.row_begin, 0, frames);
    out_seg.end = std::clamp(seg.row_end, out_seg.begin, frames);
    out_seg.flat = seg.flat;
    out_seg.label = SegmentLabel(terrain, k, variant);
    r.segments.push_back(std::move(out_seg));
  }
  return Status::Ok();
}

}  // namespace

Status LoadRenderClip(const formats::Config& config, const std::string& id, int variant, RenderClip* out) {
  const std::string& work = config.output.work;
  auto clip = std::make_unique<pipeline::CanonicalClip>();
  pipeline::ClipLabels labels;
  if (Status s = ReadClipAndLabels(work, id, clip.get(), &labels); !s.ok()) return s;
  RenderClip& r = *out;
  r = RenderClip{};
  r.id = id;
  r.source = clip->source;
  r.clip_file = pipeline::ClipPath(work, id);
  r.fps = clip->fps;
  r.frames = clip->frames();
  FillMotion(*clip, &labels, &r);
  ReadSoleOffsets(pipeline::LabelsPath(work, id), &r);

  const std::string terrain_path = pipeline::TerrainPath(work, id);
  if (!std::filesystem::exists(terrain_path)) {
    if (variant != 0) {
      return Status::Error(ErrorKind::kBadInput, terrain_path + ": no terrain file for clip '" + id +
                                                     "', so only variant 0 (a flat floor "
                                                     "estimate) exists; --variant " +
                                                     std::to_string(variant) + " is out of range");
    }
    r.terrain_mode = "floor";
    r.feet_terrain_m.assign(static_cast<std::size_t>(r.frames) * 4, r.floor_m);
    return r.Check();
  }
  if (Status s = FillTerrain(terrain_path, id, variant, &r); !s.ok()) return s;
  return r.Check();
}

}  // namespace mocapforge::inspect
