#include "pipeline/terrain_stage.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>

#include "features/rows.h"
#include "terrain/terrain_fit.h"
#include "terrain/terrain_generate.h"
#include "formats/file_io.h"
#include "formats/h5_file.h"
#include "formats/heightmap.h"
#include "formats/obj_mesh.h"
#include "formats/sha256.h"
#include "pipeline/clip_files.h"
#include "pipeline/clip_loop.h"
#include "pipeline/inputs.h"
#include "terrain/raycaster.h"
#include "pipeline/report.h"
#include "pipeline/stage_options.h"
#include "terrain/terrain_fitter.h"

namespace mocapforge::pipeline {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Foot points are taken every kFitStride-th frame for the fit (30 per second at 60 fps: a
// planted foot gives the same point for many frames); every frame for the diagnostics.
constexpr int kFitStride = 2;
constexpr int kGeneratedCells = 256;
constexpr double kGeneratedCellM = 0.1;
constexpr int kMapMaxSide = 160;
constexpr double kMapMarginM = 1.0;
constexpr int kJumpClass = 3;  // stand, walk, jog, jump, crouch

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// ---------------------------------------------------------------------------------------------
// Sources and the patch database (once per run).

struct Terrain {
  // Embree's own threads only build the scenes (before any ray is cast), so they may use as
  // many threads as the run; the rays are cast by the OpenMP threads.
  explicit Terrain(int threads) : raycaster(Options(threads)) {}
  static terrain::RaycasterOptions Options(int threads) {
    terrain::RaycasterOptions o;
    o.device_threads = threads;
    return o;
  }
  terrain::TerrainRaycaster raycaster;  // no sources in flat mode (flat variants cast no rays)
  std::vector<std::string> names;
  std::vector<terrain::Placement> placements;
  std::string key;  // hash of everything the terrain of a clip depends on besides the clip
};

// The source files of [terrain].sources, in a stable order.
Status SourceFiles(const TerrainOptions& t, std::vector<std::string>* files) {
  files->clear();
  for (const std::string& pattern : t.sources) {
    std::vector<std::string> matched = ExpandGlob(pattern);
    if (matched.empty()) {
      return Status::Error(ErrorKind::kConfig, "terrain.sources: no file matches " + pattern);
    }
    for (std::string& m : matched) files->push_back(std::move(m));
  }
  std::sort(files->begin(), files->end());
  files->erase(std::unique(files->begin(), files->end()), files->end());
  return Status::Ok();
}

bool EndsWith(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Writes the generated maps to WORK/terrain/generated/ unless they are there for this key.
Status WriteGenerated(const std::string& dir, const std::string& key, const TerrainOptions& t,
                      std::vector<std::string>* names) {
  for (int i = 0; i < t.generated; ++i) names->push_back(terrain::TerrainSetPath(dir, i));
  std::string stored;
  if (formats::ReadFileInto(dir + "/KEY", &stored).ok() && stored == key) return Status::Ok();
  if (Status s = terrain::WriteTerrainSet(dir, t.seed, t.generated, kGeneratedCells, kGeneratedCellM); !s.ok()) {
    return s;
  }
  return formats::WriteFileAtomic(dir + "/KEY", key);
}

// The patch database: WORK/terrain/patches.h5, sampled unless it is there for this key.
Status PatchDatabase(const std::string& path, const std::string& key,
                     std::span<const terrain::SourceExtent> extents, const TerrainOptions& t,
                     std::vector<terrain::Placement>* out) {
  {
    std::unique_ptr<formats::H5Reader> r;
    std::string stored;
    std::vector<double> flat;
    std::vector<std::uint64_t> dims;
    if (formats::H5Reader::Open(path, &r).ok() && r->GetAttribute("/", "patches_key", &stored).ok() &&
        stored == key && r->ReadFloat64("/placements", &flat, &dims).ok() && dims.size() == 2 &&
        dims[1] == 4 && dims[0] == static_cast<std::uint64_t>(t.patch_count)) {
      out->resize(static_cast<std::size_t>(dims[0]));
      for (std::size_t i = 0; i < out->size(); ++i) {
        (*out)[i] = {static_cast<int>(flat[i * 4]), flat[i * 4 + 1], flat[i * 4 + 2], flat[i * 4 + 3]};
      }
      return Status::Ok();
    }
  }
  if (Status s = terrain::SamplePatches(extents, t.patch_count, t.patch_size_m, t.seed, out); !s.ok()) {
    return Status::Error(ErrorKind::kConfig, "terrain: " + s.message());
  }
  std::vector<double> flat;
  flat.reserve(out->size() * 4);
  for (const terrain::Placement& p : *out) {
    flat.insert(flat.end(), {static_cast<double>(p.source), p.x, p.z, p.yaw});
  }
  std::unique_ptr<formats::H5Writer> w;
  if (Status s = formats::H5Writer::Create(path, &w); !s.ok()) return s;
  const std::uint64_t dims[] = {out->size(), 4};
  for (Status s : {w->WriteFloat64("/placements", flat, dims),
                   w->SetAttribute("/", "format", std::string("mocapforge-patches")),
                   w->SetAttribute("/", "patches_key", key),
                   w->SetAttribute("/placements", "columns", std::string("source, x (m), z (m), yaw (rad)"))}) {
    if (!s.ok()) return s;
  }
  return w->Commit();
}

// The names and checksums of the sources go into the key; nothing is loaded yet.
Status TerrainKey(const TerrainOptions& t, Terrain* terrain, std::vector<std::string>* files) {
  terrain->key = TerrainBaseKey(t);
  if (t.mode != formats::TerrainMode::kFit) return Status::Ok();
  if (Status s = SourceFiles(t, files); !s.ok()) return s;
  std::string sources_key;
  if (files->empty()) {
    sources_key = "generated seed=" + std::to_string(t.seed) + " count=" + std::to_string(t.generated);
  }
  for (const std::string& file : *files) {
    std::string sha;
    if (Status s = formats::Sha256File(file, &sha); !s.ok()) return s;
    sources_key += file + "=" + sha + "\n";
  }
  terrain->key += "\nsources=" + formats::Sha256Hex(sources_key);
  return Status::Ok();
}

// Loads (or generates) the sources, builds their scenes and the patch database.
Status LoadTerrain(const std::string& work_dir, const TerrainOptions& t, const std::vector<std::string>& files,
                   Terrain* terrain) {
  const std::string dir = work_dir + "/terrain";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Status::Error(ErrorKind::kIo, dir + ": cannot create directory: " + ec.message());
  terrain::TerrainRaycaster& rc = terrain->raycaster;
  if (files.empty()) {
    const std::vector<formats::Heightmap> maps =
        terrain::GenerateTerrainSet(t.seed, t.generated, kGeneratedCells, kGeneratedCellM);
    if (Status s = WriteGenerated(dir + "/generated", terrain->key, t, &terrain->names); !s.ok()) return s;
    for (std::size_t i = 0; i < maps.size(); ++i) {
      if (Status s = rc.AddHeightmap(maps[i], terrain->names[i]); !s.ok()) return s;
    }
  } else {
    formats::GridOptions grid;
    grid.cell_m = t.cell_m;
    grid.height_scale = t.height_scale;
    for (const std::string& file : files) {
      terrain->names.push_back(file);
      if (EndsWith(file, ".obj") || EndsWith(file, ".OBJ")) {
        formats::TriangleMesh mesh;
        if (Status s = formats::LoadObjFile(file, &mesh); !s.ok()) return s;
        if (Status s = rc.AddMesh(mesh, file); !s.ok()) return s;
      } else {
        formats::Heightmap map;
        if (Status s = formats::LoadHeightmapFile(file, grid, &map); !s.ok()) return s;
        if (Status s = rc.AddHeightmap(map, file); !s.ok()) return s;
      }
    }
  }
  if (Status s = rc.Commit(); !s.ok()) return s;
  return PatchDatabase(dir + "/patches.h5", terrain->key, rc.Extents(), t, &terrain->placements);
}

// ---------------------------------------------------------------------------------------------
// One clip.

struct SegmentPlan {
  int row_begin, row_end, window_begin, window_end;
};

// Cuts the row frames [first, last] at footstep cycle starts (phase wrapping), merged so each
// segment has at least min_len frames, with evenly spaced cuts where steps are more than
// max_len apart.
std::vector<SegmentPlan> PlanSegments(int frames, int first, int last, int step, double fps,
                                      std::span<const double> phase) {
  std::vector<SegmentPlan> out;
  auto window = [&](int b, int e) {
    return SegmentPlan{b, e, std::max(0, b - 6 * step), std::min(frames, e + 6 * step)};
  };
  if (first > last) {
    out.push_back({0, 0, 0, frames});
    return out;
  }
  const int min_len = std::max(1, static_cast<int>(std::lround(kMinSegmentSeconds * fps)));
  const int max_len = std::max(min_len, static_cast<int>(std::lround(kMaxSegmentSeconds * fps)));
  std::vector<int> cuts;  // candidate cuts in (first, last]
  int previous = first;
  auto add_cut = [&](int c) {
    // Evenly spaced cuts where the gap since the previous one is longer than max_len.
    const int gap = c - previous;
    if (gap > max_len) {
      const int pieces = (gap + max_len - 1) / max_len;
      for (int k = 1; k < pieces; ++k) cuts.push_back(previous + static_cast<int>(std::lround(static_cast<double>(gap) * k / pieces)));
    }
    cuts.push_back(c);
    previous = c;
  };
  for (int f = first + 1; f <= last; ++f) {
    if (phase[static_cast<std::size_t>(f)] < phase[static_cast<std::size_t>(f - 1)] - 0.5) add_cut(f);
  }
  add_cut(last + 1);
  int begin = first;
  for (int c : cuts) {
    if (c - begin < min_len && c != last + 1) continue;
    if (c == last + 1 && c - begin < min_len && !out.empty()) {
      out.back() = window(out.back().row_begin, c);  // a short tail joins the segment before
      begin = c;
      break;
    }
    out.push_back(window(begin, c));
    begin = c;
  }
  return out;
}

// The raw heights (before offset and correction) of a variant's source under world xz.
void RawHeights(const terrain::TerrainRaycaster& rc, const terrain::TerrainVariant& v,
                std::span<const Eigen::Vector2d> xz_world, std::span<double> out, terrain::QueryStats* stats) {
  if (v.placement.source == terrain::kFlatSource) {
    std::fill(out.begin(), out.end(), 0.0);
    return;
  }
  std::vector<Eigen::Vector2d> xz_patch(xz_world.begin(), xz_world.end());
  for (Eigen::Vector2d& p : xz_patch) p -= v.origin_xz;
  rc.HeightsUnderPlacement(v.placement, xz_patch, out, stats);
}

struct SegmentWork {
  SegmentPlan plan{};
  terrain::FitResult fit;
  Status status;
  terrain::QueryStats rays;
  std::vector<double> root;  // [variants][window frames][3]
  std::vector<double> feet;  // [variants][window frames][4]
  std::vector<ClipTerrain::VariantInfo> info;
  double before_max = 0.0, after_max = 0.0, penetration_max = 0.0;
};

// Everything but I/O for one clip.
struct ClipInputsForTerrain {
  const CanonicalClip* clip;
  const ClipLabels* labels;
  const LabelledClip* labelled;
};

class ClipFitter {
 public:
  ClipFitter(const TerrainOptions& options, const Terrain& terrain, const ClipInputsForTerrain& in)
      : options_(options), terrain_(terrain), clip_(*in.clip), labels_(*in.labels), labelled_(*in.labelled),
        row_options_(options.Rows()), fit_(options.mode == formats::TerrainMode::kFit) {}

  Status Run(int threads, ClipTerrain* out, TerrainedClip* summary);

 private:
  void Prepare();
  void FitOne(SegmentWork* w, int fit_threads) const;
  void BuildMap(const std::vector<SegmentWork>& work, ClipTerrain* out, terrain::QueryStats* stats) const;

  const TerrainOptions& options_;
  const Terrain& terrain_;
  const CanonicalClip& clip_;
  const ClipLabels& labels_;
  const LabelledClip& labelled_;
  const features::RowOptions row_options_;
  const bool fit_;
  int frames_ = 0;
  std::vector<Eigen::Vector3d> feet_;  // [frames * 4] contact joints, world
  std::array<double, 4> sole_{};
  std::vector<std::uint8_t> airborne_;
  features::RootFrames root_;
};

void ClipFitter::Prepare() {
  frames_ = clip_.frames();
  const std::array<int, 4> cj = clip_.profile.contact_joints();
  feet_.resize(static_cast<std::size_t>(frames_) * 4);
  for (int f = 0; f < frames_; ++f) {
    for (int k = 0; k < 4; ++k) {
      feet_[static_cast<std::size_t>(f) * 4 + static_cast<std::size_t>(k)] =
          clip_.global.position[clip_.global.index(f, cj[static_cast<std::size_t>(k)])];
    }
  }
  // The label stage measures each joint's planted clearance above y = 0; the clip's floor is
  // at FlatFloorHeight, so a planted joint sits clearance - floor above its sole.
  const double floor = features::FlatFloorHeight(clip_.global, clip_.skeleton, clip_.profile);
  for (std::size_t k = 0; k < 4; ++k) sole_[k] = labelled_.planted_clearance_m[k] - floor;
  features::ComputeRootFramesFor(clip_.global, clip_.profile, clip_.fps, row_options_.facing_sigma_s, &root_);
  airborne_.assign(static_cast<std::size_t>(frames_), 0);
  for (int f = 0; f < frames_; ++f) {
    const float* g = labels_.gait.data() + static_cast<std::size_t>(f) * 5;
    const int dominant = static_cast<int>(std::max_element(g, g + 5) - g);
    bool any = false;
    for (std::size_t k = 0; k < 4; ++k) any = any || labels_.contacts[static_cast<std::size_t>(f) * 4 + k] >= 0.5f;
    airborne_[static_cast<std::size_t>(f)] = (dominant == kJumpClass && !any) ? 1 : 0;
  }
}

void ClipFitter::FitOne(SegmentWork* w, int fit_threads) const {
  const SegmentPlan& p = w->plan;
  terrain::FootSamples fit_feet;
  terrain::FootSamplesFromJoints(feet_, labels_.contacts, frames_, p.window_begin, p.window_end, sole_, airborne_,
                                  kFitStride, &fit_feet);
  if (fit_) {
    terrain::FitOptions fo;
    fo.k = options_.variants;
    // The pruning passes keep at least the variants asked for (terrain.variants up to
    // patch_count is a valid config; the default 192 candidates would be too few past it).
    fo.coarse_keep = std::max(fo.coarse_keep, fo.k);
    fo.flat_threshold_m = options_.flat_threshold_m;
    terrain::FitRunOptions run;
    run.threads = fit_threads;
    w->status = terrain::FitSegment(terrain_.raycaster, terrain_.placements, fit_feet, fo, &w->fit, run);
  } else {
    w->status = terrain::FitFlat(fit_feet, &w->fit);
  }
  if (!w->status.ok()) return;
  w->rays.Add(w->fit.rays);
  const terrain::TerrainRaycaster& rc = terrain_.raycaster;
  // Diagnostics on every frame of the window.
  terrain::FootSamples every;
  terrain::FootSamplesFromJoints(feet_, labels_.contacts, frames_, p.window_begin, p.window_end, sole_, airborne_, 1,
                                  &every);
  std::vector<Eigen::Vector2d> every_xz;
  every.AllXz(&every_xz);
  std::vector<double> raw(every_xz.size());
  const int n = p.window_end - p.window_begin;
  std::vector<Eigen::Vector2d> root_xz(static_cast<std::size_t>(n) * 3), feet_xz(static_cast<std::size_t>(n) * 4);
  for (int f = p.window_begin; f < p.window_end; ++f) {
    const std::size_t i = static_cast<std::size_t>(f - p.window_begin);
    const Eigen::Vector3d& c = root_.position[static_cast<std::size_t>(f)];
    const Eigen::Vector2d& d = root_.facing[static_cast<std::size_t>(f)];
    const Eigen::Vector2d centre(c.x(), c.z());
    const Eigen::Vector2d left(d.y(), -d.x());  // the root's +x axis: the character's left
    root_xz[i * 3 + 0] = centre;
    root_xz[i * 3 + 1] = centre + kSideOffsetM * left;
    root_xz[i * 3 + 2] = centre - kSideOffsetM * left;
    for (std::size_t k = 0; k < 4; ++k) {
      const Eigen::Vector3d& q = feet_[static_cast<std::size_t>(f) * 4 + k];
      feet_xz[i * 4 + k] = {q.x(), q.z()};
    }
  }
  const std::size_t nv = w->fit.variants.size();
  w->root.resize(nv * root_xz.size());
  w->feet.resize(nv * feet_xz.size());
  for (std::size_t v = 0; v < nv; ++v) {
    terrain::TerrainVariant& variant = w->fit.variants[v];
    terrain::VariantHeights(rc, variant, root_xz, std::span<double>(w->root).subspan(v * root_xz.size(), root_xz.size()), &w->rays);
    terrain::VariantHeights(rc, variant, feet_xz, std::span<double>(w->feet).subspan(v * feet_xz.size(), feet_xz.size()), &w->rays);
    RawHeights(rc, variant, every_xz, raw, &w->rays);
    for (std::size_t c = 0; c < every.contact_y.size(); ++c) {
      w->before_max = std::max(w->before_max, std::abs(every.contact_y[c] - (raw[c] + variant.offset_y)));
    }
    (void)terrain::MeasureVariant(every, raw, &variant);
    w->after_max = std::max(w->after_max, variant.max_contact_error_m);
    w->penetration_max = std::max(w->penetration_max, variant.max_penetration_m);
    const terrain::Placement& pl = variant.placement;
    w->info.push_back({pl.source, pl.x, pl.z, pl.yaw, variant.offset_y, variant.score.score,
                       variant.max_contact_error_m, variant.max_penetration_m});
  }
}

void ClipFitter::BuildMap(const std::vector<SegmentWork>& work, ClipTerrain* out, terrain::QueryStats* stats) const {
  // Bounds of the root path and the feet, with a margin.
  double lo_x = std::numeric_limits<double>::infinity(), lo_z = lo_x, hi_x = -lo_x, hi_z = -lo_x;
  for (const Eigen::Vector3d& p : feet_) {
    lo_x = std::min(lo_x, p.x()), hi_x = std::max(hi_x, p.x());
    lo_z = std::min(lo_z, p.z()), hi_z = std::max(hi_z, p.z());
  }
  for (const Eigen::Vector3d& p : root_.position) {
    lo_x = std::min(lo_x, p.x()), hi_x = std::max(hi_x, p.x());
    lo_z = std::min(lo_z, p.z()), hi_z = std::max(hi_z, p.z());
  }
  if (!std::isfinite(lo_x)) return;
  lo_x -= kMapMarginM, lo_z -= kMapMarginM, hi_x += kMapMarginM, hi_z += kMapMarginM;
  double cell = 0.1;
  while ((hi_x - lo_x) / cell + 1 > kMapMaxSide || (hi_z - lo_z) / cell + 1 > kMapMaxSide) cell *= 2.0;
  const int width = static_cast<int>(std::ceil((hi_x - lo_x) / cell)) + 1;
  const int depth = static_cast<int>(std::ceil((hi_z - lo_z) / cell)) + 1;
  out->map_width = width;
  out->map_depth = depth;
  out->map_origin_x = lo_x;
  out->map_origin_z = lo_z;
  out->map_cell_m = cell;
  // Each cell belongs to the segment whose row frames' root path passes nearest.
  std::vector<Eigen::Vector2d> path;
  std::vector<int> path_segment;
  for (std::size_t s = 0; s < work.size(); ++s) {
    const SegmentPlan& p = work[s].plan;
    const int b = p.row_begin < p.row_end ? p.row_begin : p.window_begin;
    const int e = p.row_begin < p.row_end ? p.row_end : p.window_end;
    for (int f = b; f < e; f += 5) {
      path.emplace_back(root_.position[static_cast<std::size_t>(f)].x(), root_.position[static_cast<std::size_t>(f)].z());
      path_segment.push_back(static_cast<int>(s));
    }
  }
  std::vector<std::vector<Eigen::Vector2d>> cells(work.size());
  std::vector<std::vector<std::size_t>> cell_index(work.size());
  for (int iz = 0; iz < depth; ++iz) {
    for (int ix = 0; ix < width; ++ix) {
      const Eigen::Vector2d c(lo_x + ix * cell, lo_z + iz * cell);
      double best = std::numeric_limits<double>::infinity();
      int seg = 0;
      for (std::size_t k = 0; k < path.size(); ++k) {
        const double d = (path[k] - c).squaredNorm();
        if (d < best) best = d, seg = path_segment[k];
      }
      cells[static_cast<std::size_t>(seg)].push_back(c);
      cell_index[static_cast<std::size_t>(seg)].push_back(static_cast<std::size_t>(iz) * static_cast<std::size_t>(width) + static_cast<std::size_t>(ix));
    }
  }
  const std::size_t per_variant = static_cast<std::size_t>(width) * static_cast<std::size_t>(depth);
  out->map_heights.assign(static_cast<std::size_t>(out->variants) * per_variant, std::numeric_limits<float>::quiet_NaN());
  std::vector<double> h;
  for (std::size_t s = 0; s < work.size(); ++s) {
    if (cells[s].empty()) continue;
    h.resize(cells[s].size());
    const std::size_t nv = work[s].fit.variants.size();
    for (int v = 0; v < out->variants; ++v) {
      const std::size_t use = std::min(static_cast<std::size_t>(v), nv - 1);
      terrain::VariantHeights(terrain_.raycaster, work[s].fit.variants[use], cells[s], h, stats);
      for (std::size_t k = 0; k < h.size(); ++k) {
        out->map_heights[static_cast<std::size_t>(v) * per_variant + cell_index[s][k]] = static_cast<float>(h[k]);
      }
    }
  }
}

Status ClipFitter::Run(int threads, ClipTerrain* out, TerrainedClip* summary) {
  Prepare();
  *out = ClipTerrain{};
  out->mode = fit_ ? "fit" : "flat";
  out->frames = frames_;
  out->source_names = terrain_.names;
  int first = 0, last = -1;
  features::RowRange(frames_, clip_.fps, row_options_, &first, &last);
  const int step = std::max(1, static_cast<int>(std::lround(clip_.fps / 6.0)));
  std::vector<SegmentPlan> plans;
  if (fit_) {
    plans = PlanSegments(frames_, first, last, step, clip_.fps, labels_.phase);
  } else {
    plans.push_back({std::max(first, 0), std::max(first, last + 1), 0, frames_});
  }
  plans.front().window_begin = 0;  // the per-frame views cover the whole clip
  plans.back().window_end = frames_;
  std::vector<SegmentWork> work(plans.size());
  for (std::size_t s = 0; s < plans.size(); ++s) work[s].plan = plans[s];
  const int nseg = static_cast<int>(work.size());
  if (nseg >= threads && threads > 1) {
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (int s = 0; s < nseg; ++s) FitOne(&work[static_cast<std::size_t>(s)], 1);
  } else {
    for (SegmentWork& w : work) FitOne(&w, threads);
  }
  terrain::QueryStats rays;
  for (const SegmentWork& w : work) {
    if (!w.status.ok()) return w.status;
    rays.Add(w.rays);
  }
  // Store.
  *summary = TerrainedClip{};
  for (const SegmentWork& w : work) {
    ClipTerrain::Segment seg;
    seg.row_begin = w.plan.row_begin;
    seg.row_end = w.plan.row_end;
    seg.window_begin = w.plan.window_begin;
    seg.window_end = w.plan.window_end;
    seg.variants = static_cast<int>(w.fit.variants.size());
    seg.flat = w.fit.flat;
    out->segments.push_back(seg);
    out->window_heights.push_back(w.root);
    out->variant_info.push_back(w.info);
    out->variants = std::max(out->variants, seg.variants);
    summary->flat_segments += seg.flat ? 1 : 0;
    summary->contact_residual_before_max_m = std::max(summary->contact_residual_before_max_m, w.before_max);
    summary->contact_residual_max_m = std::max(summary->contact_residual_max_m, w.after_max);
    summary->penetration_max_m = std::max(summary->penetration_max_m, w.penetration_max);
  }
  // Per-frame views: each frame from the segment whose rows hold it (the nearest one outside).
  const std::size_t V = static_cast<std::size_t>(out->variants), F = static_cast<std::size_t>(frames_);
  out->root_heights.assign(V * F * 3, 0.0);
  out->feet_heights.assign(V * F * 4, 0.0);
  for (int f = 0; f < frames_; ++f) {
    std::size_t s = 0;
    while (s + 1 < work.size() && f >= work[s + 1].plan.row_begin) ++s;
    const SegmentWork& w = work[s];
    const std::size_t n = static_cast<std::size_t>(w.plan.window_end - w.plan.window_begin);
    const std::size_t i = static_cast<std::size_t>(f - w.plan.window_begin);
    const std::size_t nv = w.fit.variants.size();
    for (std::size_t v = 0; v < V; ++v) {
      const std::size_t use = std::min(v, nv - 1);
      for (std::size_t c = 0; c < 3; ++c) out->root_heights[(v * F + static_cast<std::size_t>(f)) * 3 + c] = w.root[(use * n + i) * 3 + c];
      for (std::size_t c = 0; c < 4; ++c) out->feet_heights[(v * F + static_cast<std::size_t>(f)) * 4 + c] = w.feet[(use * n + i) * 4 + c];
    }
  }
  BuildMap(work, out, &rays);
  summary->id = clip_.id;
  summary->source = clip_.source;
  summary->ok = true;
  summary->variants = out->variants;
  summary->segments = nseg;
  summary->ray_retries = rays.retried;
  summary->rays = rays.rays;
  return Status::Ok();
}


// The summary stored in an up-to-date file.
bool FreshTerrain(const std::string& path, const std::string& hash, TerrainedClip* out) {
  if (!ReadTerrainSummary(path, hash, out)) return false;
  out->ok = true;
  out->up_to_date = true;
  return true;
}

}  // namespace

namespace {

// The sources are loaded, and their scenes and the patch database built, when the first clip
// that is not up to date needs them: when every clip is up to date, never.
struct LazyTerrain {
  Terrain terrain;
  std::vector<std::string> files;
  bool prepared = false;
  double setup_seconds = 0.0;
};

// One clip: its terrain up to date, or fitted and written, or skipped. A non-ok Status fails
// the run (the sources cannot be loaded, or an internal error).
Status TerrainOne(const formats::Config& config, const TerrainOptions& terrain_options, const RunOptions& options,
                  int threads, const LabelledClip& c, LazyTerrain* lazy, TerrainedClip* out) {
  out->id = c.id;
  out->source = c.source;
  const auto clip_start = Clock::now();
  CanonicalClip clip;
  ClipLabels labels;
  const std::string& work = config.output.work;
  Status st = ReadClip(ClipPath(work, c.id), &clip);
  if (st.ok()) st = ReadLabels(LabelsPath(work, c.id), &labels);
  if (st.ok() && labels.frames != clip.frames()) {
    st = Status::Error(ErrorKind::kBadInput, c.id + ": labels and clip disagree on frames (rerun with --force)");
  }
  if (st.ok()) {
    const std::string path = TerrainPath(work, c.id);
    const std::string hash = TerrainHash(lazy->terrain.key, {clip.source_sha256, clip.settings_hash, clip.mirrored},
                                            ReadStageHash(LabelsPath(work, c.id), ClipFile::kLabels));
    if (!options.force && FreshTerrain(path, hash, out)) {
      out->id = c.id;
      out->source = c.source;
    } else {
      if (!lazy->prepared) {
        const auto setup = Clock::now();
        if (Status s = LoadTerrain(work, terrain_options, lazy->files, &lazy->terrain); !s.ok()) return s;
        lazy->setup_seconds = Seconds(setup);
        lazy->prepared = true;
      }
      ClipTerrain t;
      ClipFitter fitter(terrain_options, lazy->terrain, {&clip, &labels, &c});
      st = fitter.Run(threads, &t, out);
      if (st.ok()) st = WriteClipTerrain(path, hash, t, *out);
    }
  }
  if (!st.ok()) {
    if (st.kind() == ErrorKind::kInternal) return st;
    out->ok = false;
    out->reason = st.message();
  }
  out->seconds = Seconds(clip_start);
  return Status::Ok();
}

nlohmann::json ReportFields(const TerrainedClip& c) {
  if (!c.ok) return nlohmann::json::object();
  return {{"variants", c.variants},
          {"segments", c.segments},
          {"flat_segments", c.flat_segments},
          {"contact_residual_before_max_m", c.contact_residual_before_max_m},
          {"contact_residual_max_m", c.contact_residual_max_m},
          {"penetration_max_m", c.penetration_max_m},
          {"ray_retries", c.ray_retries},
          {"rays", c.rays},
          {"up_to_date", c.up_to_date}};
}

}  // namespace

Status RunTerrain(const formats::Config& config, const RunOptions& options,
                  const std::vector<LabelledClip>& labelled, TerrainResult* result) {
  const auto start = Clock::now();
  *result = TerrainResult{};
  std::vector<const LabelledClip*> todo;
  for (const LabelledClip& c : labelled) {
    if (c.ok) todo.push_back(&c);
  }
  // The key first: when every clip is up to date, the sources are never loaded.
  const int threads = LoopThreads(options);
  LazyTerrain lazy{Terrain(threads), {}, false, 0.0};
  const TerrainOptions terrain_options = StageOptionsFor(config).terrain;
  if (Status s = TerrainKey(terrain_options, &lazy.terrain, &lazy.files); !s.ok()) return s;
  // Clips one after another: each segment fit uses every thread. HDF5 is only touched between
  // fits, from this thread, so the reads and writes need no lock.
  std::vector<TerrainedClip> outcomes;
  const Status s = ForEachClip<TerrainedClip>(
      options, {"terrain", 1, false}, static_cast<int>(todo.size()),
      [&](int i, int, std::vector<TerrainedClip>* out) {
        out->emplace_back();
        return TerrainOne(config, terrain_options, options, threads, *todo[static_cast<std::size_t>(i)], &lazy,
                          &out->back());
      },
      &outcomes);
  if (!s.ok()) return s;
  result->setup_seconds = lazy.setup_seconds;
  result->sources = lazy.terrain.raycaster.source_count();
  result->placements = static_cast<int>(lazy.terrain.placements.size());
  const nlohmann::json extra = {{"mode", std::string(formats::ToString(terrain_options.mode))},
                                {"sources", result->sources},
                                {"placements", result->placements},
                                {"setup_seconds", result->setup_seconds}};
  return FinishClipStage(options, {WorkReportPath(config, options), "terrain", false}, std::move(outcomes),
                         ReportFields, extra, start, result);
}

}  // namespace mocapforge::pipeline
