#include "inspect/eval.h"

#include <stdlib.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <set>
#include <string_view>

#include "features/rows.h"
#include "formats/bvh.h"
#include "formats/config.h"
#include "formats/file_io.h"
#include "formats/h5_file.h"
#include "formats/heightmap.h"
#include "formats/obj_mesh.h"
#include "formats/sha256.h"
#include "pipeline/clip_files.h"
#include "pipeline/ingest.h"
#include "pipeline/label.h"
#include "pipeline/stage_options.h"
#include "terrain/raycaster.h"

namespace mocapforge::inspect {
namespace fs = std::filesystem;
namespace {

bool EndsWith(std::string_view s, std::string_view suffix) {
  if (s.size() < suffix.size()) return false;
  std::string lower(s.substr(s.size() - suffix.size()));
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  return lower == suffix;
}

bool IsMesh(const std::string& path) { return EndsWith(path, ".obj"); }
bool IsHeightmap(const std::string& path) {
  return EndsWith(path, ".txt") || EndsWith(path, ".pgm") || EndsWith(path, ".f32") || EndsWith(path, ".raw");
}

// A fresh directory under the system's temporary directory, removed with its contents.
class ScratchDir {
 public:
  ScratchDir() {
    std::string pattern = (fs::temp_directory_path() / "mocapforge-eval-XXXXXX").string();
    if (::mkdtemp(pattern.data()) != nullptr) path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ec;
    if (!path_.empty()) fs::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// The reference captures: the config that processes them (its input.files list them).
struct Reference {
  std::string kind = "none";
  formats::Config config;
};

Status ReadDatasetConfig(const std::string& dir, std::vector<std::string>* warnings, formats::Config* config) {
  const std::string manifest_path = dir + "/manifest.json";
  std::string text;
  if (Status s = formats::ReadFileInto(manifest_path, &text); !s.ok()) {
    return Status::Error(ErrorKind::kBadInput, dir + ": not a dataset directory (" + s.message() + ")");
  }
  const nlohmann::json manifest = nlohmann::json::parse(text, nullptr, false);
  if (manifest.is_discarded() || !manifest.contains("shards") || !manifest["shards"].is_array() ||
      manifest["shards"].empty() || !manifest["shards"][0].contains("name") ||
      !manifest["shards"][0]["name"].is_string()) {
    return Status::Error(ErrorKind::kBadInput, manifest_path + ": expected a JSON object whose \"shards\" list "
                                               "names at least one shard");
  }
  // Every shard carries the config and the clip list of the whole dataset: the first one does.
  const std::string shard = dir + "/" + manifest["shards"][0]["name"].get<std::string>();
  std::unique_ptr<formats::H5Reader> reader;
  std::string config_text, clips_text;
  Status s = formats::H5Reader::Open(shard, &reader);
  if (s.ok()) s = reader->GetAttribute("/", "config", &config_text);
  if (s.ok()) s = reader->GetAttribute("/", "clips", &clips_text);
  if (!s.ok()) return Status::Error(ErrorKind::kBadInput, shard + ": " + s.message());
  if (Status c = formats::LoadConfig(config_text, shard + ":config", config); !c.ok()) {
    return Status::Error(ErrorKind::kBadInput, c.message());
  }
  const nlohmann::json clips = nlohmann::json::parse(clips_text, nullptr, false);
  if (clips.is_discarded() || !clips.is_array()) {
    return Status::Error(ErrorKind::kBadInput, shard + ": attribute clips: expected a JSON list");
  }
  config->input.files.clear();
  for (const nlohmann::json& c : clips) {
    if (!c.is_object() || !c.contains("path") || !c["path"].is_string()) {
      return Status::Error(ErrorKind::kBadInput, shard + ": attribute clips: expected a \"path\" in every entry");
    }
    if (c.value("mirrored", false)) continue;  // mirror images are made from their originals
    const std::string path = c["path"].get<std::string>();
    if (std::find(config->input.files.begin(), config->input.files.end(), path) != config->input.files.end()) continue;
    config->input.files.push_back(path);
    std::string bytes;
    if (formats::ReadFileInto(path, &bytes).ok() && c.contains("sha256") && c["sha256"].is_string() &&
        formats::Sha256Hex(bytes) != c["sha256"].get<std::string>()) {
      warnings->push_back(path + ": changed since the dataset was built (sha256 differs); measuring it as it is now");
    }
  }
  if (config->input.files.empty()) {
    return Status::Error(ErrorKind::kBadInput, shard + ": attribute clips lists no clip");
  }
  return Status::Ok();
}

Status LoadReference(const EvalOptions& options, std::vector<std::string>* warnings, Reference* out) {
  if (options.reference.empty()) return Status::Ok();
  std::error_code ec;
  if (fs::is_directory(options.reference, ec)) {
    out->kind = "dataset";
    return ReadDatasetConfig(options.reference, warnings, &out->config);
  }
  out->kind = "config";
  return formats::LoadConfigFile(options.reference, &out->config);
}

// What penetration is measured against: a terrain source, or each clip's flat floor.
class Ground {
 public:
  Status Load(const EvalOptions& options, const formats::TerrainConfig& terrain) {
    if (options.terrain.empty()) return Status::Ok();
    Status s;
    if (IsMesh(options.terrain)) {
      formats::TriangleMesh mesh;
      s = formats::LoadObjFile(options.terrain, &mesh);
      if (s.ok()) s = raycaster_.AddMesh(mesh, options.terrain);
    } else {
      formats::GridOptions grid;
      grid.cell_m = options.terrain_cell_m.value_or(terrain.cell_m);
      grid.height_scale = options.terrain_height_scale.value_or(terrain.height_scale);
      formats::Heightmap map;
      s = formats::LoadHeightmapFile(options.terrain, grid, &map);
      if (s.ok()) s = raycaster_.AddHeightmap(map, options.terrain);
    }
    if (s.ok()) s = raycaster_.Commit();
    if (!s.ok()) return Status::Error(ErrorKind::kBadInput, s.message());
    has_terrain_ = true;
    name_ = "terrain " + options.terrain;
    return Status::Ok();
  }
  const std::string& name() const { return name_; }
  bool has_terrain() const { return has_terrain_; }

  // Ground heights under `points`; the flat floor `floor_y` without a terrain (or use_floor).
  void Heights(std::span<const Eigen::Vector3d> points, double floor_y, bool use_floor,
               std::vector<double>* out) const {
    out->assign(points.size(), floor_y);
    if (!has_terrain_ || use_floor) return;
    std::vector<Eigen::Vector2d> xz(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) xz[i] = {points[i].x(), points[i].z()};
    raycaster_.Heights(0, xz, *out, nullptr);
  }

 private:
  terrain::TerrainRaycaster raycaster_;
  bool has_terrain_ = false;
  std::string name_ = "flat floor (each clip's estimate)";
};

// Joints with rotation channels in the source BVH, by joint index.
Status RotationJoints(const std::string& source, formats::BvhReader* reader, int joints,
                      std::vector<std::uint8_t>* rotate) {
  formats::BvhFile file;
  if (Status s = reader->Read(source, &file); !s.ok()) return s;
  if (static_cast<int>(file.joints.size()) != joints) {
    return Status::Error(ErrorKind::kBadInput, source + ": changed while it was being read");
  }
  rotate->assign(file.joints.size(), 0);
  for (std::size_t j = 0; j < file.joints.size(); ++j) {
    const formats::BvhJoint& joint = file.joints[j];
    for (std::size_t c = 0; c < joint.channel_count; ++c) {
      if (!formats::IsPosition(joint.channels[c])) (*rotate)[j] = 1;
    }
  }
  return Status::Ok();
}

// One canonical clip's figures, added to *sums. use_floor: measure against its flat floor even
// when a terrain is loaded (the reference captures).
Status AddClip(const pipeline::CanonicalClip& clip, const pipeline::LabelOptions& labels, const Ground& ground,
               bool use_floor, formats::BvhReader* reader, EvalSums* sums, int* rotation_joints) {
  std::vector<std::uint8_t> rotate;
  if (Status s = RotationJoints(clip.source, reader, clip.skeleton.joint_count(), &rotate); !s.ok()) return s;
  *rotation_joints = static_cast<int>(std::count(rotate.begin(), rotate.end(), std::uint8_t{1}));
  AddJointAngleUpdate(clip.local, rotate, sums);

  const pipeline::AutomaticLabels automatic = pipeline::ComputeAutomaticLabels(clip, labels);
  const int frames = clip.frames();
  const std::array<int, 4> cj = clip.profile.contact_joints();
  std::vector<Eigen::Vector3d> feet, points;
  feet.reserve(static_cast<std::size_t>(frames) * 4);
  for (int f = 0; f < frames; ++f) {
    for (int j : cj) {
      const std::size_t i = clip.global.index(f, j);
      feet.push_back(clip.global.position[i]);
      points.push_back(clip.global.position[i]);
      if (clip.skeleton.has_end_site[static_cast<std::size_t>(j)]) {
        points.push_back(clip.global.position[i] + clip.global.rotation[i] * clip.skeleton.end_sites[static_cast<std::size_t>(j)]);
      }
    }
  }
  AddFootFigures(feet, automatic.contacts, automatic.gait, frames, clip.fps, sums);
  std::vector<double> heights;
  ground.Heights(points, features::FlatFloorHeight(clip.global, clip.skeleton, clip.profile), use_floor, &heights);
  AddPenetration(points, heights, sums);
  return Status::Ok();
}

// Runs the pipeline's ingest over `files` with `config`'s input settings into `work`, then
// calls visit(clip) for every clip ingested, in input order.
template <typename Visit>
Status IngestEach(formats::Config config, const std::vector<std::string>& files, const std::string& work,
                  bool strict, int threads, std::vector<std::string>* skipped, Visit visit) {
  config.input.files = files;
  config.input.mirror = false;
  config.output.work = work;
  pipeline::RunOptions run;
  run.threads = threads;
  run.strict = strict;
  run.quiet = true;
  pipeline::IngestResult ingested;
  if (Status s = pipeline::RunIngest(config, run, &ingested); !s.ok()) return s;
  for (const pipeline::IngestedClip& c : ingested.clips) {
    if (!c.ok) {
      skipped->push_back(c.reason);
      continue;
    }
    pipeline::CanonicalClip clip;
    if (Status s = pipeline::ReadClip(pipeline::ClipPath(work, c.id), &clip); !s.ok()) return s;
    if (Status s = visit(clip); !s.ok()) return s;
  }
  return Status::Ok();
}

SkeletonShape ShapeOf(const features::Skeleton& s) { return {s.names, s.parents}; }

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < 8; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > 8) out += ", ... (" + std::to_string(names.size()) + " in all)";
  return out;
}

Status EvaluateReference(const Reference& ref, const EvalOptions& options, const Ground& ground,
                         const std::string& work, EvalReport* report, SkeletonShape* skeleton, std::string* skeleton_source) {
  EvalSums sums;
  EvalColumn column;
  column.name = "reference";
  column.path = options.reference;
  column.ground = "flat floor (each clip's estimate)";
  formats::BvhReader reader;
  const pipeline::LabelOptions labels = pipeline::StageOptionsFor(ref.config).label;
  std::vector<std::string> skipped;
  Status s = IngestEach(ref.config, ref.config.input.files, work, false, options.threads, &skipped,
                        [&](const pipeline::CanonicalClip& clip) {
                          if (skeleton_source->empty()) {
                            *skeleton = ShapeOf(clip.skeleton);
                            *skeleton_source = clip.source;
                          }
                          return AddClip(clip, labels, ground, true, &reader, &sums, &column.rotation_joints);
                        });
  if (!s.ok()) return s.kind() == ErrorKind::kConfig ? Status::Error(ErrorKind::kConfig, options.reference + ": " + s.message()) : s;
  for (const std::string& reason : skipped) report->warnings.push_back("reference clip skipped: " + reason);
  if (sums.clips == 0) {
    return Status::Error(ErrorKind::kBadInput, options.reference + ": no reference clip could be read" +
                                                   (skipped.empty() ? std::string() : " (" + skipped.front() + ")"));
  }
  column.figures = FiguresOf(sums);
  report->reference = column;
  return Status::Ok();
}

// Reads `path` as far as its skeleton and compares it with the reference's.
Status CheckSkeleton(const std::string& path, const SkeletonShape& reference, const std::string& reference_source,
                     formats::BvhReader* reader) {
  formats::BvhFile file;
  features::Skeleton skeleton;
  if (Status s = reader->Read(path, &file); !s.ok()) return s;
  if (Status s = features::BuildSkeleton(file, path, &skeleton); !s.ok()) return s;
  const std::string diff = SkeletonDifference(ShapeOf(skeleton), reference);
  if (diff.empty()) return Status::Ok();
  return Status::Error(ErrorKind::kBadInput,
                       path + ": the skeleton does not match the reference's (" + reference_source + "): " + diff);
}

}  // namespace

Status EvalOptions::Check() const {
  std::string problems;
  if (motion.empty()) problems += "expected at least one MOTION.bvh file\n";
  if (terrain_cell_m && !(*terrain_cell_m > 0.0)) problems += "--terrain-cell: expected a cell size > 0 m\n";
  if (terrain_height_scale && !(*terrain_height_scale > 0.0)) problems += "--terrain-scale: expected a scale > 0\n";
  if (!terrain.empty() && !IsMesh(terrain) && !IsHeightmap(terrain)) {
    problems += "--terrain " + terrain + ": expected a heightmap (.txt, .pgm, .f32, .raw) or a mesh (.obj)\n";
  }
  if (threads < 0) problems += "--threads: expected a number >= 0\n";
  if (problems.empty()) return Status::Ok();
  problems.pop_back();
  return Status::Error(ErrorKind::kConfig, problems);
}

std::string SkeletonDifference(const SkeletonShape& motion, const SkeletonShape& reference) {
  const std::set<std::string> in_motion(motion.names.begin(), motion.names.end());
  const std::set<std::string> in_reference(reference.names.begin(), reference.names.end());
  std::vector<std::string> missing, extra, reparented;
  for (const std::string& n : reference.names) {
    if (!in_motion.count(n)) missing.push_back(n);
  }
  for (const std::string& n : motion.names) {
    if (!in_reference.count(n)) extra.push_back(n);
  }
  auto parent_name = [](const SkeletonShape& s, std::size_t i) {
    return s.parents[i] < 0 ? std::string("(root)") : s.names[static_cast<std::size_t>(s.parents[i])];
  };
  std::string out;
  if (!missing.empty()) out += "missing joints: " + JoinNames(missing);
  if (!extra.empty()) out += std::string(out.empty() ? "" : "; ") + "joints not in the reference: " + JoinNames(extra);
  if (!out.empty()) return out;
  for (std::size_t i = 0; i < motion.names.size(); ++i) {
    if (motion.names[i] != reference.names[i]) {
      return "joint " + std::to_string(i) + " is '" + motion.names[i] + "', the reference's is '" + reference.names[i] + "'";
    }
    if (parent_name(motion, i) != parent_name(reference, i)) {
      reparented.push_back(motion.names[i] + " (parent " + parent_name(motion, i) + ", the reference's " +
                           parent_name(reference, i) + ")");
    }
  }
  if (!reparented.empty()) return "joints with another parent: " + JoinNames(reparented);
  return "";
}

Status RunEval(const EvalOptions& options, EvalReport* report) {
  *report = EvalReport{};
  if (Status s = options.Check(); !s.ok()) return s;
  Reference ref;
  if (Status s = LoadReference(options, &report->warnings, &ref); !s.ok()) return s;
  report->reference_kind = ref.kind;
  report->fps = ref.config.input.fps;
  Ground ground;
  if (Status s = ground.Load(options, ref.config.terrain); !s.ok()) return s;
  const ScratchDir scratch;
  if (scratch.path().empty()) {
    return Status::Error(ErrorKind::kInternal, "cannot create a scratch directory under " + fs::temp_directory_path().string());
  }
  SkeletonShape skeleton;
  std::string skeleton_source;
  if (ref.kind != "none") {
    if (Status s = EvaluateReference(ref, options, ground, scratch.path() + "/reference", report, &skeleton, &skeleton_source);
        !s.ok()) {
      return s;
    }
  }
  std::vector<std::string> files;
  for (const std::string& m : options.motion) {
    if (std::find(files.begin(), files.end(), m) == files.end()) files.push_back(m);
  }
  formats::BvhReader reader;
  if (!skeleton_source.empty()) {
    // Before ingest, so that a foreign skeleton is named as such rather than as a profile error.
    for (const std::string& path : files) {
      if (Status s = CheckSkeleton(path, skeleton, skeleton_source, &reader); !s.ok()) return s;
    }
  }
  const pipeline::LabelOptions labels = pipeline::StageOptionsFor(ref.config).label;
  std::vector<std::string> skipped;
  Status s = IngestEach(ref.config, files, scratch.path() + "/motion", true, options.threads, &skipped,
                        [&](const pipeline::CanonicalClip& clip) {
                          EvalSums sums;
                          EvalColumn column;
                          column.name = fs::path(clip.source).filename().string();
                          column.path = clip.source;
                          column.ground = ground.name();
                          if (Status a = AddClip(clip, labels, ground, false, &reader, &sums, &column.rotation_joints);
                              !a.ok()) {
                            return a;
                          }
                          column.figures = FiguresOf(sums);
                          report->motion.push_back(column);
                          return Status::Ok();
                        });
  if (!s.ok()) return s;
  if (!skipped.empty()) return Status::Error(ErrorKind::kBadInput, skipped.front());
  return Status::Ok();
}

}  // namespace mocapforge::inspect
