#include "pipeline/features_stage.h"

#include <omp.h>

#include <chrono>
#include <cstdio>
#include <limits>
#include <memory>

#include "formats/sha256.h"
#include "pipeline/clip_files.h"
#include "pipeline/progress.h"
#include "pipeline/report.h"
#include "pipeline/terrain_stage.h"

namespace mocapforge::pipeline {
namespace {

// Bumped whenever rows computed from the same inputs change.
constexpr const char* kFeatureAlgorithm = "features-3";

std::string FeaturesHash(const CanonicalClip& clip, const std::string& labels_hash,
                         const features::RowOptions& o, const std::string& terrain_key) {
  std::string key = kFeatureAlgorithm;
  key += "\nclip=" + clip.source_sha256 + "/" + clip.settings_hash + (clip.mirrored ? "/m" : "");
  key += "\nlabels=" + labels_hash;
  key += "\nlayout=" + std::string(formats::ToString(o.layout)) + " rotation=" +
         std::string(formats::ToString(o.rotation)) + " past_relative_to=" +
         std::string(formats::ToString(o.past_relative_to)) + " past=";
  for (int k : o.past_frames) key += std::to_string(k) + ",";
  char buf[64];
  std::snprintf(buf, sizeof buf, " sigma=%.17g units=%.17g", o.facing_sigma_s, o.pfnn_units_per_metre);
  key += buf;
  key += "\nterrain=" + terrain_key;
  return formats::Sha256Hex(key);
}

bool FreshSummary(const std::string& path, const std::string& hash, FeaturedClip* out) {
  RowsSummary s;
  if (!ReadRowsSummary(path, hash, &s)) return false;
  out->rows = s.rows;
  out->variants = s.variants;
  out->x_dim = s.x_dim;
  out->y_dim = s.y_dim;
  out->layout_json = s.layout_json;
  out->ok = true;
  out->up_to_date = true;
  return true;
}

}  // namespace

features::RowOptions RowOptionsFor(const formats::Config& config) {
  features::RowOptions o;
  o.layout = config.features.layout;
  o.rotation = config.features.rotation;
  o.past_relative_to = config.features.past_relative_to;
  o.past_frames = config.features.past_frames;
  return o;
}

Status RunFeatures(const formats::Config& config, const RunOptions& options,
                   const std::vector<LabelledClip>& labelled, FeatureResult* result) {
  const auto start = std::chrono::steady_clock::now();
  *result = FeatureResult{};
  const features::RowOptions row_options = RowOptionsFor(config);
  std::vector<const LabelledClip*> todo;
  for (const LabelledClip& c : labelled) {
    if (c.ok) todo.push_back(&c);
  }
  const int n = static_cast<int>(todo.size());
  std::vector<FeaturedClip> outcomes(static_cast<std::size_t>(n));
  if (options.threads > 0) omp_set_num_threads(options.threads);

  {  // the progress display ends with the loop, before the skip lines below
  const ProgressScope progress(options.progress, "features", n);
#pragma omp parallel
  {
  // One set of row buffers per thread, reused clip after clip: a build's rows are several
  // times the memory, and fresh buffers would be page-faulted (and zeroed) for every clip.
  ClipRows stored;
  features::Rows rows;
  std::vector<double> heights;
#pragma omp for schedule(dynamic, 1)
  for (int i = 0; i < n; ++i) {
    const ProgressTick tick(progress);
    const LabelledClip& c = *todo[static_cast<std::size_t>(i)];
    FeaturedClip& out = outcomes[static_cast<std::size_t>(i)];
    out.id = c.id;
    out.source = c.source;
    const std::string path = FeaturesPath(config.output.work, c.id);
    CanonicalClip clip;
    ClipLabels labels;
    Status read_status;
    std::string hash;
    bool fresh = false;
    ClipTerrain terrain;
    const std::string terrain_path = TerrainPath(config.output.work, c.id);
#pragma omp critical(hdf5)
    {
      read_status = ReadClip(ClipPath(config.output.work, c.id), &clip);
      if (read_status.ok()) read_status = ReadLabels(LabelsPath(config.output.work, c.id), &labels);
      if (read_status.ok()) read_status = ReadClipTerrain(terrain_path, &terrain);
      if (read_status.ok()) {
        hash = FeaturesHash(clip, ReadStageHash(LabelsPath(config.output.work, c.id), ClipFile::kLabels), row_options,
                            ReadStageHash(terrain_path, ClipFile::kTerrain));
        fresh = !options.force && FreshSummary(path, hash, &out);
      }
    }
    if (!read_status.ok()) {
      out.reason = read_status.message();
      continue;
    }
    if (fresh) continue;
    if (labels.frames != clip.frames() || terrain.frames != clip.frames()) {
      out.reason = c.id + ": labels, terrain and clip disagree on frames (rerun with --force)";
      continue;
    }
    if (row_options.layout == formats::Layout::kPfnn && (clip.skeleton.joint_count() != 31 || clip.fps != 60.0)) {
      out.reason = clip.source + ": the pfnn layout needs the 31-joint CMU/PFNN skeleton at 60 fps (this clip has " +
                   std::to_string(clip.skeleton.joint_count()) + " joints at " + std::to_string(clip.fps) + " fps)";
      continue;
    }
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
    // One copy of the rows per terrain variant (as PFNN): variant v of every segment that has
    // one, each segment's rows against its own terrain. Frames outside a segment's window are
    // never read by its rows (NaN would show if they were).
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
    if (stored.count == 0) {
      out.reason = clip.source + ": no frame has its whole feature window inside the clip";
      continue;
    }
    bool finite = true;
    for (float v : stored.x) finite = finite && std::isfinite(v);
    for (float v : stored.y) finite = finite && std::isfinite(v);
    if (!finite) {
      out.reason = clip.source + ": non-finite feature values";
      continue;
    }
    Status write_status;
#pragma omp critical(hdf5)
    write_status = WriteClipRows(path, hash, stored, terrain.variants);
    if (!write_status.ok()) {
      out.reason = write_status.message();
      continue;
    }
    out.ok = true;
    out.rows = stored.count;
    out.variants = terrain.variants;
    out.x_dim = stored.x_dim;
    out.y_dim = stored.y_dim;
    out.layout_json = stored.layout_json;
  }
  }  // omp parallel
  }

  std::vector<ClipReport> report;
  for (FeaturedClip& c : outcomes) {
    if (!c.ok) {
      ++result->skipped;
      if (!options.quiet) std::fprintf(stderr, "mocapforge: skipped %s: %s\n", c.id.c_str(), c.reason.c_str());
    } else if (c.up_to_date) {
      ++result->up_to_date;
    } else {
      ++result->written;
    }
    ClipReport r{c.id, c.source, c.ok, c.reason, nlohmann::json::object()};
    if (c.ok) r.fields = {{"rows", c.rows}, {"variants", c.variants}, {"x_dim", c.x_dim}, {"y_dim", c.y_dim}, {"up_to_date", c.up_to_date}};
    report.push_back(std::move(r));
    result->clips.push_back(std::move(c));
  }
  result->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const nlohmann::json summary = {{"clips", result->clips.size()}, {"written", result->written},
                                  {"up_to_date", result->up_to_date}, {"skipped", result->skipped},
                                  {"seconds", result->seconds},
                                  {"layout", std::string(formats::ToString(row_options.layout))}};
  if (Status s = MergeReport(WorkReportPath(config, options), "features", summary, report, false); !s.ok()) {
    return s;
  }
  if (options.strict && result->skipped > 0) {
    for (const FeaturedClip& c : result->clips) {
      if (!c.ok) return Status::Error(ErrorKind::kBadInput, c.reason);
    }
  }
  return Status::Ok();
}

}  // namespace mocapforge::pipeline
