#include "pipeline/features_stage.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include "pipeline/clip_files.h"
#include "pipeline/clip_loop.h"
#include "pipeline/stage_options.h"

namespace mocapforge::pipeline {
namespace {

bool FreshSummary(const std::string& path, const std::string& hash, FeaturedClip* out) {
  if (!ReadRowsSummary(path, hash, out)) return false;
  out->ok = true;
  out->up_to_date = true;
  return true;
}

}  // namespace

namespace {

// One set of row buffers per thread, reused clip after clip: a build's rows are several times
// the memory, and fresh buffers would be page-faulted (and zeroed) for every clip.
struct RowBuffers {
  ClipRows stored;
  features::Rows rows;
  std::vector<double> heights;
};

// The rows of every terrain variant of a clip into buffers->stored (as PFNN): variant v of
// every segment that has one, each segment's rows against its own terrain. Frames outside a
// segment's window are never read by its rows (NaN would show if they were).
void ExtractClipRows(const CanonicalClip& clip, const ClipLabels& labels, const ClipTerrain& terrain,
                     const features::RowOptions& row_options, RowBuffers* buffers) {
  features::ClipSignals signals;
  signals.frames = clip.frames();
  signals.fps = clip.fps;
  signals.global = &clip.global;
  signals.profile = &clip.profile;
  const std::vector<int> feature_joints = features::FeatureJoints(clip.skeleton, clip.profile);
  signals.joints = feature_joints;
  signals.contacts = labels.contacts;
  signals.gait = labels.gait;
  signals.phase = labels.phase;
  signals.dphase = labels.dphase;
  features::RootFrames root;
  features::ComputeRootFramesFor(clip.global, clip.profile, clip.fps, row_options.facing_sigma_s, &root);
  signals.root = &root;
  const features::Layout layout = features::MakeLayout(clip.profile, static_cast<int>(feature_joints.size()), row_options);
  ClipRows& stored = buffers->stored;
  features::Rows& rows = buffers->rows;
  std::vector<double>& heights = buffers->heights;
  stored.Clear();
  stored.x_dim = layout.x_dim();
  stored.y_dim = layout.y_dim();
  stored.layout_json = features::LayoutToJson(layout);
  heights.resize(static_cast<std::size_t>(clip.frames()) * 3);
  for (int v = 0; v < terrain.variants; ++v) {
    for (std::size_t s = 0; s < terrain.segments.size(); ++s) {
      const ClipTerrain::Segment& seg = terrain.segments[s];
      if (v >= seg.variants || seg.row_begin >= seg.row_end) continue;
      std::fill(heights.begin(), heights.end(), std::numeric_limits<double>::quiet_NaN());
      const double* h = terrain.WindowHeight(static_cast<int>(s), v, seg.window_begin);
      std::copy(h, h + static_cast<std::ptrdiff_t>(seg.window_end - seg.window_begin) * 3,
                heights.begin() + static_cast<std::ptrdiff_t>(seg.window_begin) * 3);
      signals.heights = heights;
      signals.row_begin = seg.row_begin;
      signals.row_end = seg.row_end;
      features::ExtractRows(signals, layout, row_options, &rows);
      stored.count += rows.count;
      stored.x.insert(stored.x.end(), rows.x.begin(), rows.x.end());
      stored.y.insert(stored.y.end(), rows.y.begin(), rows.y.end());
      stored.p.insert(stored.p.end(), rows.p.begin(), rows.p.end());
      stored.frame.insert(stored.frame.end(), rows.frame.begin(), rows.frame.end());
      stored.gait.insert(stored.gait.end(), rows.gait.begin(), rows.gait.end());
      stored.terrain.insert(stored.terrain.end(), static_cast<std::size_t>(rows.count), static_cast<std::uint16_t>(v));
    }
  }
}

// Why a clip's inputs give no rows, or empty when they fit.
std::string Unfit(const CanonicalClip& clip, const ClipLabels& labels, const ClipTerrain& terrain,
                  const features::RowOptions& row_options) {
  if (labels.frames != clip.frames() || terrain.frames != clip.frames()) {
    return clip.id + ": labels, terrain and clip disagree on frames (rerun with --force)";
  }
  if (row_options.layout == formats::Layout::kPfnn && (clip.skeleton.joint_count() != 31 || clip.fps != 60.0)) {
    return clip.source + ": the pfnn layout needs the 31-joint CMU/PFNN skeleton at 60 fps (this clip has " +
           std::to_string(clip.skeleton.joint_count()) + " joints at " + std::to_string(clip.fps) + " fps)";
  }
  return {};
}

// One clip: its rows up to date, or computed and written, or skipped.
FeaturedClip FeatureOne(const formats::Config& config, const RunOptions& options,
                        const features::RowOptions& row_options, const LabelledClip& c, RowBuffers* buffers) {
  FeaturedClip out;
  out.id = c.id;
  out.source = c.source;
  const std::string& work = config.output.work;
  const std::string path = FeaturesPath(work, c.id);
  CanonicalClip clip;
  ClipLabels labels;
  ClipTerrain terrain;
  std::string hash;
  bool fresh = false;
  const Status read_status = Serialised([&] {
    Status s = ReadClip(ClipPath(work, c.id), &clip);
    if (s.ok()) s = ReadLabels(LabelsPath(work, c.id), &labels);
    if (s.ok()) s = ReadClipTerrain(TerrainPath(work, c.id), &terrain);
    if (!s.ok()) return s;
    hash = FeaturesHash({row_options}, {clip.source_sha256, clip.settings_hash, clip.mirrored},
                        ReadStageHash(LabelsPath(work, c.id), ClipFile::kLabels),
                        ReadStageHash(TerrainPath(work, c.id), ClipFile::kTerrain));
    fresh = !options.force && FreshSummary(path, hash, &out);
    return s;
  });
  if (!read_status.ok()) {
    out.reason = read_status.message();
    return out;
  }
  if (fresh) return out;
  out.reason = Unfit(clip, labels, terrain, row_options);
  if (!out.reason.empty()) return out;
  ExtractClipRows(clip, labels, terrain, row_options, buffers);
  const ClipRows& stored = buffers->stored;
  if (stored.count == 0) {
    out.reason = clip.source + ": no frame has its whole feature window inside the clip";
    return out;
  }
  bool finite = true;
  for (float v : stored.x) finite = finite && std::isfinite(v);
  for (float v : stored.y) finite = finite && std::isfinite(v);
  if (!finite) {
    out.reason = clip.source + ": non-finite feature values";
    return out;
  }
  const Status write_status = Serialised([&] { return WriteClipRows(path, hash, stored, terrain.variants); });
  if (!write_status.ok()) {
    out.reason = write_status.message();
    return out;
  }
  out.ok = true;
  out.rows = stored.count;
  out.variants = terrain.variants;
  out.x_dim = stored.x_dim;
  out.y_dim = stored.y_dim;
  out.layout_json = stored.layout_json;
  return out;
}

nlohmann::json ReportFields(const FeaturedClip& c) {
  if (!c.ok) return nlohmann::json::object();
  return {{"rows", c.rows}, {"variants", c.variants}, {"x_dim", c.x_dim}, {"y_dim", c.y_dim}, {"up_to_date", c.up_to_date}};
}

}  // namespace

Status RunFeatures(const formats::Config& config, const RunOptions& options,
                   const std::vector<LabelledClip>& labelled, FeatureResult* result) {
  const auto start = std::chrono::steady_clock::now();
  *result = FeatureResult{};
  const features::RowOptions row_options = StageOptionsFor(config).features.rows;
  std::vector<const LabelledClip*> todo;
  for (const LabelledClip& c : labelled) {
    if (c.ok) todo.push_back(&c);
  }
  std::vector<RowBuffers> buffers(static_cast<std::size_t>(LoopThreads(options)));
  std::vector<FeaturedClip> outcomes;
  const Status s = ForEachClip<FeaturedClip>(
      options, {"features"}, static_cast<int>(todo.size()),
      [&](int i, int thread, std::vector<FeaturedClip>* out) {
        out->push_back(FeatureOne(config, options, row_options, *todo[static_cast<std::size_t>(i)],
                                  &buffers[static_cast<std::size_t>(thread)]));
        return Status::Ok();
      },
      &outcomes);
  if (!s.ok()) return s;
  const nlohmann::json extra = {{"layout", std::string(formats::ToString(row_options.layout))}};
  return FinishClipStage(options, {WorkReportPath(config, options), "features", false}, std::move(outcomes),
                         ReportFields, extra, start, result);
}

}  // namespace mocapforge::pipeline
