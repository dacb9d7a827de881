// Benchmarks of terrain height queries and segment fitting (Google Benchmark). Figures and
// the machine they were measured on: docs/terrain.md.
//
//  BM_RaycastHeights/<mode>     TerrainRaycaster::Heights on batches of 65,536 points spread
//                               like the fitter's (512 points under each of 128 patches of one
//                               source): rays/s; mode = packet16 | stream | single |
//                               packet16_unsorted. With /threads:2, two threads query at once.
//  BM_BilinearLookup            formats::Heightmap::At on the same points (the floor: no rays)
//  BM_FitSegment/<n>/<mode>/<t> terrain::FitSegment of one ~500-point walking segment against
//                               n = 1,000 or 20,000 placements of 128 x 128-cell patches;
//                               mode 0 = coarse-to-fine (the default), 1 = exhaustive; t OpenMP
//                               threads (FitRunOptions::threads)
//  BM_TopKAgreement/<n>         once: coarse-to-fine vs exhaustive top 10 on 20 synthetic
//                               segments and the real windows of the corpus clip cmu/01_01
//                               fitted with the flat shortcut off (counters: agree_synthetic,
//                               agree_real in %, segments, and worst_regret_pct: how much larger
//                               the sum of the pruned top-10 scores is than the exhaustive one)
//
// The sources are six generated maps (terrain/terrain_generate.h, one of each kind), 512 x
// 512 cells of 0.05 m (25.6 m), so a 128-cell patch is 6.4 m. The corpus is $MOCAPFORGE_CORPUS
// if set, else MOCAPFORGE_CORPUS_DIR.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "features/contacts.h"
#include "terrain/terrain_fit.h"
#include "terrain/terrain_generate.h"
#include "formats/bvh.h"
#include "formats/heightmap.h"
#include "pipeline/raw_clip.h"
#include "terrain/raycaster.h"
#include "terrain/terrain_fitter.h"
#include "tests/support/synthetic_walk.h"

#ifndef MOCAPFORGE_CORPUS_DIR
#define MOCAPFORGE_CORPUS_DIR "../shared/corpus"
#endif

namespace {

namespace features = mocapforge::features;
namespace formats = mocapforge::formats;
namespace terrain = mocapforge::terrain;
namespace pipeline = mocapforge::pipeline;
using terrain::FootSamples;
using terrain::Placement;

constexpr int kCells = 512;
constexpr double kCellM = 0.05;
constexpr double kPatchM = 128 * kCellM;

struct World {
  std::vector<formats::Heightmap> maps;
  std::vector<std::unique_ptr<terrain::TerrainRaycaster>> casters;  // one per RayBatchMode
  std::vector<Placement> placements_1k, placements_20k;
  std::vector<Eigen::Vector2d> query_xz;  // source 0 frame
};

terrain::TerrainRaycaster* MakeCaster(const std::vector<formats::Heightmap>& maps,
                                       terrain::RayBatchMode mode, bool sort) {
  terrain::RaycasterOptions options;
  options.mode = mode;
  options.sort_rays = sort;
  auto* rc = new terrain::TerrainRaycaster(options);
  for (const formats::Heightmap& m : maps) {
    if (!rc->AddHeightmap(m).ok()) std::abort();
  }
  if (!rc->Commit().ok()) std::abort();
  return rc;
}

World& TheWorld() {
  static World* world = [] {
    auto* w = new World;
    w->maps = terrain::GenerateTerrainSet(1, 6, kCells, kCellM);
    w->casters.emplace_back(MakeCaster(w->maps, terrain::RayBatchMode::kPacket16, true));
    w->casters.emplace_back(MakeCaster(w->maps, terrain::RayBatchMode::kStream, true));
    w->casters.emplace_back(MakeCaster(w->maps, terrain::RayBatchMode::kSingle, true));
    w->casters.emplace_back(MakeCaster(w->maps, terrain::RayBatchMode::kPacket16, false));
    const auto extents = w->casters[0]->Extents();
    if (!terrain::SamplePatches(extents, 1000, kPatchM, 7, &w->placements_1k).ok()) std::abort();
    if (!terrain::SamplePatches(extents, 20000, kPatchM, 7, &w->placements_20k).ok()) {
      std::abort();
    }
    // 128 patches of source 0 x 512 random points in a 5 m disc.
    terrain::TerrainRng rng(3);
    const double margin = kPatchM / std::numbers::sqrt2;
    for (int p = 0; p < 128; ++p) {
      const Placement placement{0, rng.Uniform(margin, 25.6 - margin),
                                rng.Uniform(margin, 25.6 - margin), rng.Uniform(0.0, 6.28)};
      std::vector<Eigen::Vector2d> patch;
      while (patch.size() < 512) {
        const Eigen::Vector2d q(rng.Uniform(-2.5, 2.5), rng.Uniform(-2.5, 2.5));
        if (q.norm() <= 2.5) patch.push_back(q);
      }
      std::vector<Eigen::Vector2d> source(patch.size());
      terrain::SourceFromPatch(placement, patch, source);
      w->query_xz.insert(w->query_xz.end(), source.begin(), source.end());
    }
    return w;
  }();
  return *world;
}

// Segment s: tests/support/synthetic_walk.h (BenchSegment), even s on a patch of the
// sources, odd s on a tilted, slightly bumpy floor.
FootSamples SyntheticSegment(int s, const std::vector<Placement>& placements) {
  return mocapforge::testing::BenchSegment(s, *TheWorld().casters[0], placements);
}

// 4 s windows every second of the corpus clip cmu/01_01, foot points at 30 fps.
std::vector<FootSamples> CorpusSegments() {
  std::vector<FootSamples> segments;
  const char* env = std::getenv("MOCAPFORGE_CORPUS");
  const std::string dir = env != nullptr ? env : MOCAPFORGE_CORPUS_DIR;
  formats::BvhReader reader;
  pipeline::RawClip clip;
  if (!pipeline::LoadRawClip(dir + "/cmu/01_01.bvh", &reader, &clip).ok()) return segments;
  const std::array<int, 4> joints = {
      clip.skeleton.Find("LeftFoot"), clip.skeleton.Find("LeftToeBase"),
      clip.skeleton.Find("RightFoot"), clip.skeleton.Find("RightToeBase")};
  for (int j : joints) {
    if (j < 0) return segments;
  }
  const int frames = clip.global.frames;
  const double fps = clip.file.fps();
  std::vector<Eigen::Vector3d> feet(static_cast<std::size_t>(frames) * 4);
  for (int f = 0; f < frames; ++f) {
    for (std::size_t k = 0; k < 4; ++k) {
      feet[static_cast<std::size_t>(f) * 4 + k] =
          0.056444 * clip.global.position[clip.global.index(f, joints[k])];
    }
  }
  std::vector<float> contacts;
  features::ContactDiagnostics diagnostics;
  features::DetectContacts(feet, {}, frames, fps, features::ContactOptions(), &contacts,
                           &diagnostics);
  std::vector<std::uint8_t> flight(static_cast<std::size_t>(frames), 1);
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    if (contacts[i] >= 0.5f) flight[i / 4] = 0;
  }
  const int window = static_cast<int>(4.0 * fps), step = static_cast<int>(fps);
  const int stride = std::max(1, static_cast<int>(std::lround(fps / 30.0)));
  for (int begin = 0; begin + window <= frames; begin += step) {
    FootSamples s;
    terrain::FootSamplesFromJoints(feet, contacts, frames, begin, begin + window,
                                    diagnostics.planted_clearance_m, flight, stride, &s);
    segments.push_back(std::move(s));
  }
  return segments;
}

// ---- benchmarks ----------------------------------------------------------------------------

void BM_RaycastHeights(benchmark::State& state) {
  const World& world = TheWorld();
  const terrain::TerrainRaycaster& rc = *world.casters[static_cast<std::size_t>(state.range(0))];
  std::vector<double> out(world.query_xz.size());
  terrain::QueryStats stats;
  for (auto _ : state) {
    rc.Heights(0, world.query_xz, out, &stats);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(out.size()));
  state.counters["retried"] = static_cast<double>(stats.retried);
  state.counters["misses"] = static_cast<double>(stats.misses);
  static const char* kNames[] = {"packet16", "stream", "single", "packet16_unsorted"};
  state.SetLabel(kNames[state.range(0)]);
}
BENCHMARK(BM_RaycastHeights)->DenseRange(0, 3)->Threads(1)->Threads(2)->UseRealTime();

void BM_BilinearLookup(benchmark::State& state) {
  const World& world = TheWorld();
  const formats::Heightmap& map = world.maps[0];
  std::vector<double> out(world.query_xz.size());
  for (auto _ : state) {
    for (std::size_t i = 0; i < out.size(); ++i) {
      out[i] = map.At(world.query_xz[i].x(), world.query_xz[i].y());
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(out.size()));
}
BENCHMARK(BM_BilinearLookup)->Threads(1)->Threads(2)->UseRealTime();

// The fitter's options, with the pruning overridden by MOCAPFORGE_FIT_PRUNING =
// "prefilter_keep_fraction,coarse_points,coarse_keep[,coarse|full]" (the detail of pass 2;
// "0.25,32,128,full" are the defaults before docs/terrain.md's "Pruning defaults"): how that
// table's rows are measured.
terrain::FitOptions BenchFitOptions() {
  terrain::FitOptions options;
  if (const char* env = std::getenv("MOCAPFORGE_FIT_PRUNING"); env != nullptr) {
    double fraction = 0.0;
    int points = 0, keep = 0;
    char detail[16] = "";
    const int n = std::sscanf(env, "%lf,%d,%d,%15s", &fraction, &points, &keep, detail);
    const std::string d = detail;
    if (n < 3 || (n == 4 && d != "coarse" && d != "full")) {
      std::fprintf(stderr,
                   "MOCAPFORGE_FIT_PRUNING: expected FRACTION,POINTS,KEEP[,coarse|full], got %s\n",
                   env);
      std::exit(2);
    }
    options.prefilter_keep_fraction = fraction;
    options.coarse_points = points;
    options.coarse_keep = keep;
    if (n == 4) options.coarse_pass_on_coarse_detail = d == "coarse";
  }
  if (mocapforge::Status s = options.Check(); !s.ok()) {
    std::fprintf(stderr, "MOCAPFORGE_FIT_PRUNING: %s\n", s.message().c_str());
    std::exit(2);
  }
  return options;
}

void BM_FitSegment(benchmark::State& state) {
  const World& world = TheWorld();
  const std::vector<Placement>& placements =
      state.range(0) == 1000 ? world.placements_1k : world.placements_20k;
  const FootSamples feet = SyntheticSegment(0, placements);
  terrain::FitOptions options = BenchFitOptions();
  options.exhaustive = state.range(1) == 1;
  terrain::FitRunOptions run;
  run.threads = static_cast<int>(state.range(2));
  terrain::FitResult result;
  for (auto _ : state) {
    if (!terrain::FitSegment(*world.casters[0], placements, feet, options, &result, run).ok()) {
      state.SkipWithError("fit failed");
      break;
    }
    benchmark::DoNotOptimize(result.variants.data());
  }
  state.counters["points"] = static_cast<double>(feet.size());
  state.counters["rays"] = static_cast<double>(result.rays.rays);
  state.counters["rays_per_s"] = benchmark::Counter(
      static_cast<double>(result.rays.rays) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
  state.SetLabel(state.range(1) == 1 ? "exhaustive" : "coarse-to-fine");
}
BENCHMARK(BM_FitSegment)
    ->ArgsProduct({{1000, 20000}, {0, 1}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// Share of segments whose coarse-to-fine top k equals the exhaustive top k (same order).
void BM_TopKAgreement(benchmark::State& state) {
  const World& world = TheWorld();
  const std::vector<Placement>& placements =
      state.range(0) == 1000 ? world.placements_1k : world.placements_20k;
  terrain::FitRunOptions run;
  run.threads = 1;
  for (auto _ : state) {
    int agree[2] = {0, 0}, compared[2] = {0, 0};
    double worst_regret = 0.0;
    std::vector<FootSamples> segments;
    for (int s = 0; s < 20; ++s) segments.push_back(SyntheticSegment(s, placements));
    const std::size_t synthetic = segments.size();
    for (FootSamples& s : CorpusSegments()) segments.push_back(std::move(s));
    for (std::size_t i = 0; i < segments.size(); ++i) {
      const int group = i < synthetic ? 0 : 1;
      terrain::FitOptions options = BenchFitOptions();
      if (group == 1) options.flat_threshold_m = 0.0;  // mostly a flat floor: fit anyway
      terrain::FitOptions exhaustive = options;
      exhaustive.exhaustive = true;
      terrain::FitResult fast, full;
      if (!terrain::FitSegment(*world.casters[0], placements, segments[i], options, &fast, run)
               .ok() ||
          !terrain::FitSegment(*world.casters[0], placements, segments[i], exhaustive, &full, run)
               .ok()) {
        state.SkipWithError("fit failed");
        return;
      }
      if (full.flat) continue;
      ++compared[group];
      bool same = fast.variants.size() == full.variants.size();
      for (std::size_t v = 0; same && v < full.variants.size(); ++v) {
        same = fast.variants[v].placement_index == full.variants[v].placement_index;
      }
      agree[group] += same ? 1 : 0;
      // How much worse the pruned variants fit: sum of their scores over the exhaustive sum.
      double sum_fast = 0.0, sum_full = 0.0;
      for (const auto& v : fast.variants) sum_fast += v.score.score;
      for (const auto& v : full.variants) sum_full += v.score.score;
      if (sum_full > 0.0) worst_regret = std::max(worst_regret, sum_fast / sum_full - 1.0);
    }
    state.counters["agree_synthetic_pct"] = 100.0 * agree[0] / std::max(compared[0], 1);
    state.counters["synthetic_segments"] = compared[0];
    state.counters["agree_real_pct"] = 100.0 * agree[1] / std::max(compared[1], 1);
    state.counters["real_segments"] = compared[1];
    state.counters["worst_regret_pct"] = 100.0 * worst_regret;
  }
}
BENCHMARK(BM_TopKAgreement)->Arg(1000)->Arg(20000)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
