#include "pipeline/shard_stage.h"

#include <omp.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "formats/file_io.h"
#include "formats/h5_file.h"
#include "formats/sha256.h"
#include "pipeline/clip_files.h"
#include "pipeline/dataset_files.h"
#include "pipeline/dataset_split.h"
#include "pipeline/inputs.h"
#include "pipeline/progress.h"
#include "pipeline/report.h"

namespace mocapforge::pipeline {
namespace fs = std::filesystem;
namespace {

// Bumped whenever shards computed from the same inputs change (shards-2: the split over the
// clips that have rows; shards-3: uncompressed chunks just over the 1 MiB chunk cache).
constexpr const char* kShardAlgorithm = "shards-3";
// HDF5's default chunk cache per open dataset (h5py's too): 1 MiB. ChunkRows sizes chunks
// against it (docs/format.md, "Chunks").
constexpr std::uint64_t kChunkCacheBytes = 1 << 20;

// splitmix64: a small, fully specified generator, so shuffles are the same everywhere.
std::uint64_t SplitMix(std::uint64_t* state) {
  std::uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// One shard's rows, columns of every per-row dataset.
struct Buffer {
  int x_dim = 0, y_dim = 0;
  bool has_p = false;
  std::vector<float> x, y, p;
  std::vector<std::uint32_t> clip, frame;
  std::vector<std::uint8_t> mirrored, gait;
  std::vector<std::uint16_t> terrain;
  std::int64_t rows() const { return static_cast<std::int64_t>(frame.size()); }

  // Capacity for `rows` rows in every column, so that appending never reallocates (a
  // reallocation holds the old and the new copy at once). Untouched capacity costs no memory.
  void Reserve(std::size_t rows) {
    x.reserve(rows * static_cast<std::size_t>(x_dim));
    y.reserve(rows * static_cast<std::size_t>(y_dim));
    if (has_p) p.reserve(rows);
    clip.reserve(rows);
    frame.reserve(rows);
    mirrored.reserve(rows);
    gait.reserve(rows);
    terrain.reserve(rows);
  }
  // Empties every column, keeping the capacity (no page is given back and faulted in again).
  void Clear() {
    for (auto* v : {&x, &y, &p}) v->clear();
    clip.clear();
    frame.clear();
    mirrored.clear();
    gait.clear();
    terrain.clear();
  }
  // Applies a permutation of the rows (Fisher-Yates with splitmix64): row i becomes the old row
  // order[i]. In place, one cycle of the permutation at a time, with one row of scratch.
  void Shuffle(std::uint64_t seed) {
    const std::size_t n = frame.size();
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = i;
    std::uint64_t state = seed;
    for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[SplitMix(&state) % i]);
    std::vector<bool> done(n);
    auto apply = [&](auto& v, std::size_t width) {
      using T = typename std::decay_t<decltype(v)>::value_type;
      std::vector<T> saved(width);
      auto row = [&](std::size_t i) { return v.begin() + static_cast<std::ptrdiff_t>(i * width); };
      std::fill(done.begin(), done.end(), false);
      for (std::size_t start = 0; start < n; ++start) {
        if (done[start]) continue;
        std::copy_n(row(start), width, saved.begin());
        for (std::size_t i = start;;) {
          done[i] = true;
          const std::size_t from = order[i];
          if (from == start) {
            std::copy_n(saved.begin(), width, row(i));
            break;
          }
          std::copy_n(row(from), width, row(i));
          i = from;
        }
      }
    };
    apply(x, static_cast<std::size_t>(x_dim));
    apply(y, static_cast<std::size_t>(y_dim));
    if (has_p) apply(p, 1);
    apply(clip, 1);
    apply(frame, 1);
    apply(mirrored, 1);
    apply(gait, 1);
    apply(terrain, 1);
  }
};

// Rows per chunk when output.chunk_rows is 0. Uncompressed: the fewest rows whose chunk is
// larger than the default chunk cache, so that HDF5 reads a random single row straight from the
// file instead of pulling its whole chunk through the cache (measured with h5py: 30-35k random
// rows/s against 0.7-3.5k for chunks just under 1 MiB; bench/read/bench_chunks.py). Compressed:
// a chunk is always decompressed whole, so it stays within the cache, where the next read of a
// neighbouring row finds it.
std::uint64_t ChunkRows(const formats::OutputConfig& out, int columns) {
  if (out.chunk_rows > 0) return static_cast<std::uint64_t>(out.chunk_rows);
  const std::uint64_t row_bytes = 4 * static_cast<std::uint64_t>(std::max(1, columns));
  if (out.compression_level == 0) return kChunkCacheBytes / row_bytes + 1;
  return std::max<std::uint64_t>(1, kChunkCacheBytes / row_bytes);
}

// Chunks of compressed datasets are filtered on all threads (formats::ChunkOptions::parallel).
formats::ParallelFor OpenMpParallelFor() {
  return [](int count, const std::function<void(int)>& body) {
#pragma omp parallel for schedule(dynamic, 1)
    for (int i = 0; i < count; ++i) body(i);
  };
}

struct ShardContext {
  const formats::Config& config;
  const features::Normalisation& nx;
  const features::Normalisation& ny;
  std::string layout_json, clips_json, config_toml;
  formats::ParallelFor parallel;
};

Status WriteShard(const ShardContext& ctx, const std::string& path, const Buffer& b) {
  std::unique_ptr<formats::H5Writer> w;
  if (Status s = formats::H5Writer::Create(path, &w); !s.ok()) return s;
  const std::uint64_t n = static_cast<std::uint64_t>(b.rows());
  const std::uint64_t xd[] = {n, static_cast<std::uint64_t>(b.x_dim)};
  const std::uint64_t yd[] = {n, static_cast<std::uint64_t>(b.y_dim)};
  const std::uint64_t d1[] = {n};
  const std::uint64_t dx[] = {static_cast<std::uint64_t>(b.x_dim)};
  const std::uint64_t dy[] = {static_cast<std::uint64_t>(b.y_dim)};
  const formats::OutputConfig& out = ctx.config.output;
  const formats::ChunkOptions cx{ChunkRows(out, b.x_dim), out.compression_level, true, ctx.parallel};
  const formats::ChunkOptions cy{ChunkRows(out, b.y_dim), out.compression_level, true, ctx.parallel};
  const formats::ChunkOptions cp{ChunkRows(out, 1), out.compression_level, true, ctx.parallel};
  if (Status s = w->WriteFloat32Chunked("/X", b.x, xd, cx); !s.ok()) return s;
  if (Status s = w->WriteFloat32Chunked("/Y", b.y, yd, cy); !s.ok()) return s;
  if (b.has_p) {
    if (Status s = w->WriteFloat32Chunked("/P", b.p, d1, cp); !s.ok()) return s;
  }
  const std::int32_t version[] = {kShardFormatVersion};
  for (Status s : {w->WriteUInt32("/clip", b.clip, d1), w->WriteUInt32("/frame", b.frame, d1),
                   w->WriteUInt8("/mirrored", b.mirrored, d1), w->WriteUInt16("/terrain", b.terrain, d1),
                   w->WriteUInt8("/gait", b.gait, d1), w->WriteFloat32("/norm/X_mean", ctx.nx.mean, dx),
                   w->WriteFloat32("/norm/X_std", ctx.nx.std, dx), w->WriteFloat32("/norm/Y_mean", ctx.ny.mean, dy),
                   w->WriteFloat32("/norm/Y_std", ctx.ny.std, dy),
                   w->SetAttribute("/", "format", std::string("mocapforge-shard")),
                   w->SetAttribute("/", "format_version", std::span<const std::int32_t>(version)),
                   w->SetAttribute("/", "layout", ctx.layout_json), w->SetAttribute("/", "clips", ctx.clips_json),
                   w->SetAttribute("/", "config", ctx.config_toml),
                   w->SetAttribute("/", "version", std::string(MOCAPFORGE_VERSION))}) {
    if (!s.ok()) return s;
  }
  return w->Commit();
}

// Every clip id the inputs give (originals and mirrors), whichever stage skips them later.
std::vector<std::string> AllClipIds(const formats::Config& config) {
  std::vector<std::string> unmatched, ids;
  for (const InputFile& in : ExpandInputs(config.input.files, config.config_dir, &unmatched)) {
    ids.push_back(in.id);
    if (config.input.mirror) ids.push_back(MirrorId(in.id));
  }
  return ids;
}

// ---- leftovers of killed runs ------------------------------------------------------------------

// Leftovers of killed runs of this build: every temporary file of the output directory, and in
// the work directory those of this run's clips and report, and of the terrain stage's shared
// files (generated maps, patch database). Partitions share the work directory (possibly from
// several machines, where a live writer's pid means nothing here): a partition removes only its
// own clips' files, and leaves the shared terrain files to an unpartitioned run.
int RemoveLeftovers(const formats::Config& config, const RunOptions& options, const std::string& dir) {
  int removed = RemoveTemporaryFiles(dir, [](const std::string&) { return true; });
  const std::string work = config.output.work;
  const std::string report_name = fs::path(WorkReportPath(config, options)).filename().string();
  const bool partitioned = options.partitioned();
  removed += RemoveTemporaryFiles(work, [&](const std::string& base) {
    return base == report_name || (!partitioned && base == "config.toml");
  });
  if (!partitioned) {
    const auto any = [](const std::string&) { return true; };
    for (const char* sub : {"/clips", "/terrain", "/terrain/generated"}) {
      removed += RemoveTemporaryFiles(work + sub, any);
    }
    return removed;
  }
  std::set<std::string> own;
  for (const std::string& id : AllClipIds(config)) {
    if (PartitionOf(OriginalId(id), options.partition_count) == options.partition_index) own.insert(id);
  }
  return removed + RemoveTemporaryFiles(work + "/clips", [&](const std::string& base) {
           // "<id>.h5", "<id>.labels.h5", "<id>.features.h5", ...: the id is what precedes the
           // first '.' that leaves a known id (ids may contain dots).
           for (std::size_t dot = base.find('.'); dot != std::string::npos; dot = base.find('.', dot + 1)) {
             if (own.count(base.substr(0, dot))) return true;
           }
           return false;
         });
}

// ---- the dataset ------------------------------------------------------------------------------

struct Selected {
  std::vector<const FeaturedClip*> clips;
  std::vector<bool> is_val;
  nlohmann::json clips_json = nlohmann::json::array();
  std::string inputs_sha256;
  std::string layout_json;
  nlohmann::json layout;  // parsed layout_json
  std::string config_toml;
};

// Removes the shard-like files of `dir` that are not in `keep` (shards of an earlier, bigger
// build, or of another one). Returns how many.
int RemoveStaleShards(const std::string& dir, const std::set<std::string>& keep) {
  std::vector<fs::path> stale;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (LooksLikeShard(name) && !keep.count(name)) stale.push_back(e.path());
  }
  int removed = 0;
  for (const fs::path& p : stale) removed += fs::remove(p, ec) ? 1 : 0;
  return removed;
}

// OUT/report.json: the work directory's report as this run left it (every stage, the shard
// stage's skips included), written atomically. It holds timings, so it is not in the manifest
// (whose bytes depend on the inputs only).
Status WriteDatasetReport(const std::string& work_report, const std::string& dir) {
  std::string text;
  if (Status s = formats::ReadFileInto(work_report, &text); !s.ok()) return s;
  return formats::WriteFileAtomic(dir + "/report.json", text);
}

// Whether `path` is a report (a JSON object of format "mocapforge-report").
bool IsReport(const std::string& path) {
  std::string text;
  if (!formats::ReadFileInto(path, &text).ok()) return false;
  const nlohmann::json r = nlohmann::json::parse(text, nullptr, false);
  return r.is_object() && r.value("format", "") == "mocapforge-report" && r.contains("clips");
}

// The manifest, written last (atomically): the dataset is complete once it exists.
Status WriteDatasetManifest(const std::string& dir, const Selected& sel, const std::string& stats_name,
                            const std::string& stats_sha, const ShardResult& result) {
  Manifest m;
  m.version = MOCAPFORGE_VERSION;
  m.config_sha256 = formats::Sha256Hex(sel.config_toml);
  m.inputs_sha256 = sel.inputs_sha256;
  m.layout_name = sel.layout.value("name", "");
  m.x_dim = sel.layout.value("x_dim", 0);
  m.y_dim = sel.layout.value("y_dim", 0);
  m.stats_name = stats_name;
  m.stats_sha256 = stats_sha;
  m.shards = result.shards;
  m.train_rows = result.train_rows;
  m.val_rows = result.val_rows;
  m.train_clips = result.train_clips;
  m.val_clips = result.val_clips;
  m.total_shards = static_cast<std::int64_t>(result.shards.size());
  m.bytes = static_cast<std::int64_t>(result.bytes);
  return WriteManifest(dir + "/manifest.json", m);
}

// Writes the shards of `sel` normalised with `nx`/`ny` into `dir` (whose manifest the caller
// removed), removes shards of an earlier build that this one did not write, then writes the
// report and, last, the manifest.
Status WriteDataset(const formats::Config& config, const RunOptions& options, const std::string& dir,
                    const Selected& sel, const features::Normalisation& nx, const features::Normalisation& ny,
                    const std::string& stats_name, const std::string& stats_sha, ShardResult* result) {
  const int x_dim = sel.layout.value("x_dim", 0), y_dim = sel.layout.value("y_dim", 0);
  ShardContext ctx{config, nx, ny, sel.layout_json, sel.clips_json.dump(), sel.config_toml, OpenMpParallelFor()};
  result->shards.clear();
  result->train_rows = result->val_rows = 0;
  result->bytes = 0;
  std::set<std::string> written_names;
  ClipRows rows;
  const ProgressScope progress(options.progress, "shards", static_cast<int>(sel.clips.size()));
  // The buffer never holds more than one shard: a clip that fills it is split across shards.
  // It is reserved once per split and reused by every shard of the split.
  // With the clip being read, that is the stage's memory (DESIGN.md section 10).
  for (const bool val : {false, true}) {
    std::int64_t split_rows = 0;
    for (std::size_t k = 0; k < sel.clips.size(); ++k) split_rows += sel.is_val[k] == val ? sel.clips[k]->rows : 0;
    const std::size_t capacity = static_cast<std::size_t>(std::min<std::int64_t>(split_rows, config.output.shard_rows));
    Buffer buffer;
    buffer.x_dim = x_dim;
    buffer.y_dim = y_dim;
    buffer.has_p = sel.layout.value("has_phase", false);
    buffer.Reserve(capacity);
    int index = 0;
    auto flush = [&]() -> Status {
      if (config.output.shuffle_rows) {
        buffer.Shuffle(config.output.seed * 1000003ULL + static_cast<std::uint64_t>(index) + (val ? 500000ULL : 0ULL));
      }
      const std::string name = ShardName(val, index++);
      const std::string path = dir + "/" + name;
      if (Status s = WriteShard(ctx, path, buffer); !s.ok()) return s;
      ShardInfo info{name, val ? "val" : "train", buffer.rows(), "", 0};
      if (Status s = formats::Sha256File(path, &info.sha256); !s.ok()) return s;
      info.bytes = static_cast<std::int64_t>(fs::file_size(path));
      result->bytes += static_cast<std::uint64_t>(info.bytes);
      (val ? result->val_rows : result->train_rows) += info.rows;
      written_names.insert(name);
      result->shards.push_back(info);
      buffer.Clear();  // keeps its memory: the next shard reuses the pages already touched
      return Status::Ok();
    };
    for (std::size_t k = 0; k < sel.clips.size(); ++k) {
      if (sel.is_val[k] != val) continue;
      if (Status s = ReadClipRows(FeaturesPath(config.output.work, sel.clips[k]->id), &rows); !s.ok()) return s;
      features::NormaliseRows(nx, rows.x);
      features::NormaliseRows(ny, rows.y);
      const std::uint8_t mirrored = sel.clips_json[k]["mirrored"].get<bool>() ? 1 : 0;
      const std::size_t xw = static_cast<std::size_t>(x_dim), yw = static_cast<std::size_t>(y_dim);
      for (std::size_t at = 0; at < static_cast<std::size_t>(rows.count);) {
        const std::size_t n = std::min(static_cast<std::size_t>(rows.count) - at,
                                       static_cast<std::size_t>(config.output.shard_rows - buffer.rows()));
        auto range = [&](const auto& v, std::size_t width) {
          return std::make_pair(v.begin() + static_cast<std::ptrdiff_t>(at * width),
                                v.begin() + static_cast<std::ptrdiff_t>((at + n) * width));
        };
        auto append = [&](auto& to, const auto& from, std::size_t width) {
          const auto [first, last] = range(from, width);
          to.insert(to.end(), first, last);
        };
        append(buffer.x, rows.x, xw);
        append(buffer.y, rows.y, yw);
        if (buffer.has_p) append(buffer.p, rows.p, 1);
        buffer.clip.insert(buffer.clip.end(), n, static_cast<std::uint32_t>(k));
        append(buffer.frame, rows.frame, 1);
        buffer.mirrored.insert(buffer.mirrored.end(), n, mirrored);
        append(buffer.terrain, rows.terrain, 1);
        append(buffer.gait, rows.gait, 1);
        at += n;
        if (buffer.rows() == config.output.shard_rows) {
          if (Status s = flush(); !s.ok()) return s;
        }
      }
      progress.Advance();
    }
    if (buffer.rows() > 0) {
      if (Status s = flush(); !s.ok()) return s;
    }
  }
  // Before the manifest: a directory with a manifest holds no shard the manifest does not list.
  result->stale_removed = RemoveStaleShards(dir, written_names);
  if (Status s = WriteDatasetReport(WorkReportPath(config, options), dir); !s.ok()) return s;
  return WriteDatasetManifest(dir, sel, stats_name, stats_sha, *result);
}

enum class Existing {
  kNone,          // no manifest, another build's, or a listed shard missing or of another size
  kShardsIntact,  // this build's shards, but stats missing or changed, no report, or an unlisted shard
  kComplete,      // this build's dataset, complete
};

// What `dir` holds of a build whose inputs hash to `inputs_sha256`; with shards, fills
// result->shards and the totals from its manifest. Shards are checked by size, the (small) stats
// file by sha256, the report (which holds timings, so has no checksum) by parsing it.
Existing CheckExisting(const std::string& dir, const std::string& inputs_sha256, ShardResult* result) {
  Manifest m;
  if (!ReadManifest(dir + "/manifest.json", &m).ok() || m.inputs_sha256 != inputs_sha256) return Existing::kNone;
  std::set<std::string> listed;
  for (const ShardInfo& s : m.shards) {
    std::error_code ec;
    const std::string p = dir + "/" + s.name;
    if (!fs::exists(p, ec) || fs::file_size(p, ec) != static_cast<std::uintmax_t>(s.bytes)) return Existing::kNone;
    listed.insert(s.name);
  }
  result->shards = m.shards;
  result->train_rows = result->val_rows = 0;
  result->bytes = 0;
  for (const ShardInfo& s : m.shards) {
    (s.split == "val" ? result->val_rows : result->train_rows) += s.rows;
    result->bytes += static_cast<std::uint64_t>(s.bytes);
  }
  std::string sha;
  bool complete = formats::Sha256File(dir + "/" + m.stats_name, &sha).ok() && sha == m.stats_sha256;
  complete = complete && IsReport(dir + "/report.json");
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (LooksLikeShard(name) && !listed.count(name)) complete = false;
  }
  return complete ? Existing::kComplete : Existing::kShardsIntact;
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Accumulates the rows of clips [0, n) that `into` maps to an accumulator (or to none: -1),
// per clip, merged in clip order.
Status AccumulateStats(const formats::Config& config, const RunOptions& options, const Selected& sel,
                       const std::function<int(std::size_t)>& into, std::vector<features::ColumnStats>* x,
                       std::vector<features::ColumnStats>* y) {
  int todo = 0;
  for (std::size_t k = 0; k < sel.clips.size(); ++k) todo += into(k) >= 0 ? 1 : 0;
  const ProgressScope progress(options.progress, "statistics", todo);
  ClipRows rows;
  for (std::size_t k = 0; k < sel.clips.size(); ++k) {
    const int target = into(k);
    if (target < 0) continue;
    if (Status s = ReadClipRows(FeaturesPath(config.output.work, sel.clips[k]->id), &rows); !s.ok()) return s;
    features::ColumnStats cx((*x)[0].dims()), cy((*y)[0].dims());
    cx.AddRows(rows.x);
    cy.AddRows(rows.y);
    (*x)[static_cast<std::size_t>(target)].Merge(cx);
    (*y)[static_cast<std::size_t>(target)].Merge(cy);
    progress.Advance();
  }
  return Status::Ok();
}

// A partition with no clip that has rows still writes (empty) partial statistics, so that
// merge-stats can check that it was given every partition.
Status WriteEmptyPartial(const formats::Config& config, const RunOptions& options, const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  StatsFile empty;
  empty.kind = "partial";
  empty.config_toml = formats::ToToml(config);
  empty.partition = {options.partition_index, options.partition_count};
  return WriteStatsFile(dir + "/stats.h5", empty);
}

bool SameStats(const features::ColumnStats& a, const features::ColumnStats& b) {
  return a.count == b.count && a.mean == b.mean && a.m2 == b.m2;
}

// Writes the partial statistics unless the file already holds exactly them (a rerun of a
// partition writes nothing when nothing changed).
Status WritePartialIfChanged(const std::string& path, const StatsFile& st) {
  StatsFile old;
  if (ReadStatsFile(path, &old).ok() && old.kind == st.kind && old.layout_json == st.layout_json &&
      old.config_toml == st.config_toml && old.partition == st.partition && old.groups == st.groups &&
      old.candidates == st.candidates && SameStats(old.x, st.x) && SameStats(old.y, st.y) &&
      old.norm_x.std == st.norm_x.std && old.norm_x.mean == st.norm_x.mean && old.norm_y.std == st.norm_y.std &&
      old.norm_y.mean == st.norm_y.mean && old.candidate_x.size() == st.candidate_x.size()) {
    bool same = true;
    for (std::size_t k = 0; k < st.candidate_x.size(); ++k) {
      same = same && SameStats(old.candidate_x[k], st.candidate_x[k]) && SameStats(old.candidate_y[k], st.candidate_y[k]);
    }
    if (same) return Status::Ok();
  }
  return WriteStatsFile(path, st);
}

// ---- the steps of RunShards --------------------------------------------------------------------

// What RunShards decides before it writes: the split's groups, the statistics and the
// normalisation the shards use.
struct ShardPlan {
  std::string dir;                   // output.dir or its part-I-of-N
  std::vector<std::string> ids;      // of sel.clips
  std::vector<std::string> groups;   // their originals, by SplitKey
  std::vector<ClipReport> report;    // the clips this stage skips
  StatsFile stats;
  features::Normalisation nx, ny;
  std::string stats_name = "stats.h5", stats_sha, inputs_extra;
};

// The first clip's layout is the dataset's; clips of another skeleton are skipped.
Status SelectClips(const std::vector<FeaturedClip>& featured, const RunOptions& options, Selected* sel,
                   ShardPlan* plan, ShardResult* result) {
  for (const FeaturedClip& c : featured) {
    if (!c.ok) continue;
    if (!sel->clips.empty() && c.layout_json != sel->clips.front()->layout_json) {
      const FeaturedClip& first = *sel->clips.front();
      result->skipped.push_back({c.id, c.source + ": its rows have another layout than the dataset's (" +
                                           std::to_string(c.x_dim) + " + " + std::to_string(c.y_dim) +
                                           " columns vs " + std::to_string(first.x_dim) + " + " +
                                           std::to_string(first.y_dim) + ", set by " + first.id +
                                           "): one dataset needs one skeleton"});
      plan->report.push_back({c.id, c.source, false, result->skipped.back().second, nlohmann::json::object()});
      if (!options.quiet) {
        std::fprintf(stderr, "mocapforge: skipped %s: %s\n", c.id.c_str(), result->skipped.back().second.c_str());
      }
      if (options.strict) return Status::Error(ErrorKind::kBadInput, result->skipped.back().second);
      continue;
    }
    sel->clips.push_back(&c);
  }
  return Status::Ok();
}

// The selection's layout, config, ids and groups; the output directory created.
Status PrepareSelection(const formats::Config& config, Selected* sel, ShardPlan* plan, ShardResult* result) {
  sel->config_toml = formats::ToToml(config);
  sel->layout_json = sel->clips.front()->layout_json;
  sel->layout = nlohmann::json::parse(sel->layout_json, nullptr, false);
  if (!sel->layout.is_object()) return Status::Error(ErrorKind::kInternal, "the features' layout JSON does not parse");
  for (const FeaturedClip* c : sel->clips) plan->ids.push_back(c->id);
  plan->groups = GroupsByKey(plan->ids, config.output.seed);
  result->groups = static_cast<int>(plan->groups.size());
  std::error_code ec;
  fs::create_directories(plan->dir, ec);
  if (ec) return Status::Error(ErrorKind::kIo, plan->dir + ": cannot create the output directory: " + ec.message());
  plan->stats.config_toml = sel->config_toml;
  plan->stats.layout_json = sel->layout_json;
  plan->stats.x = features::ColumnStats(sel->layout.value("x_dim", 0));
  plan->stats.y = features::ColumnStats(sel->layout.value("y_dim", 0));
  return Status::Ok();
}

// A partition's map step: its partial statistics (groups that may be validation groups keep
// their own accumulators) and, once merge-stats has written them, the merged statistics and the
// split. Without them result->awaiting_merge is set and the work report says so.
Status PartitionStatistics(const formats::Config& config, const RunOptions& options, Selected* sel,
                           ShardPlan* plan, ShardResult* result) {
  StatsFile& stats = plan->stats;
  const std::vector<std::string>& groups = plan->groups;
  const int x_dim = stats.x.dims(), y_dim = stats.y.dims();
  const std::size_t k_max = ValidationGroupCount(GroupsByKey(AllClipIds(config), config.output.seed).size(),
                                                 config.output.val_fraction);
  stats.kind = "partial";
  stats.partition = {options.partition_index, options.partition_count};
  stats.groups = groups;
  stats.candidates.assign(groups.begin(), groups.begin() + static_cast<std::ptrdiff_t>(std::min(k_max, groups.size())));
  std::map<std::string, int> slot;  // original -> accumulator: 0 = definite training, 1 + candidate
  for (std::size_t g = 0; g < stats.candidates.size(); ++g) slot[stats.candidates[g]] = static_cast<int>(g) + 1;
  std::vector<features::ColumnStats> ax(stats.candidates.size() + 1, features::ColumnStats(x_dim));
  std::vector<features::ColumnStats> ay(stats.candidates.size() + 1, features::ColumnStats(y_dim));
  if (Status s = AccumulateStats(config, options, *sel, [&](std::size_t k) {
        const auto it = slot.find(OriginalId(sel->clips[k]->id));
        return it == slot.end() ? 0 : it->second;
      }, &ax, &ay); !s.ok()) {
    return s;
  }
  stats.x = ax[0];
  stats.y = ay[0];
  stats.candidate_x.assign(ax.begin() + 1, ax.end());
  stats.candidate_y.assign(ay.begin() + 1, ay.end());
  stats.norm_x = features::MakeNormalisation(stats.x, LayoutBlocks(sel->layout, "x"), config.stats);
  stats.norm_y = features::MakeNormalisation(stats.y, LayoutBlocks(sel->layout, "y"), config.stats);
  const std::string partial = plan->dir + "/stats.h5";
  if (Status s = WritePartialIfChanged(partial, stats); !s.ok()) return s;
  std::string partial_sha;
  if (Status s = formats::Sha256File(partial, &partial_sha); !s.ok()) return s;
  StatsFile merged;
  const std::string merged_path = config.output.dir + "/stats.h5";
  const bool have_merged = ReadStatsFile(merged_path, &merged).ok() && merged.kind == "merged" &&
                           std::find(merged.parts.begin(), merged.parts.end(), partial_sha) != merged.parts.end();
  if (!have_merged) {
    result->awaiting_merge = true;
    std::vector<ClipReport> pending;
    for (const FeaturedClip* c : sel->clips) {
      pending.push_back({c->id, c->source, true, "", {{"rows", c->rows}, {"split", nullptr}}});
    }
    for (ClipReport& r : plan->report) pending.push_back(std::move(r));
    const nlohmann::json summary = {{"state", "awaiting merge-stats"}, {"clips", sel->clips.size()},
                                    {"groups", groups.size()}, {"candidates", stats.candidates.size()}};
    return MergeReport(WorkReportPath(config, options), "shards", summary, pending, false);
  }
  const std::set<std::string> val(merged.val_groups.begin(), merged.val_groups.end());
  for (const std::string& id : plan->ids) sel->is_val.push_back(val.count(OriginalId(id)) > 0);
  plan->nx = merged.norm_x;
  plan->ny = merged.norm_y;
  plan->stats_name = "../stats.h5";
  if (Status s = formats::Sha256File(merged_path, &plan->stats_sha); !s.ok()) return s;
  plan->inputs_extra = "\nmerged=" + plan->stats_sha;
  return Status::Ok();
}

// The clip table, the per-clip report entries (the skipped clips last) and the hash of
// everything the shards depend on.
Status MakeClipTable(const formats::Config& config, Selected* sel, ShardPlan* plan,
                     std::vector<ClipReport>* clip_reports, ShardResult* result) {
  std::string inputs_key = std::string(kShardAlgorithm) + "\n" + sel->config_toml;
  for (std::size_t k = 0; k < sel->clips.size(); ++k) {
    const FeaturedClip& c = *sel->clips[k];
    CanonicalClip header;
    if (Status s = ReadClipHeader(ClipPath(config.output.work, c.id), &header); !s.ok()) return s;
    const char* split = sel->is_val[k] ? "val" : "train";
    sel->clips_json.push_back({{"id", static_cast<int>(k)}, {"name", c.id}, {"path", header.source},
                               {"sha256", header.source_sha256}, {"fps", header.fps}, {"frames", header.frames()},
                               {"mirrored", header.mirrored}, {"split", split}});
    inputs_key += "\n" + c.id + "=" + ReadStageHash(FeaturesPath(config.output.work, c.id), ClipFile::kFeatures);
    clip_reports->push_back({c.id, c.source, true, "", {{"rows", c.rows}, {"split", split}}});
    (sel->is_val[k] ? result->val_clips : result->train_clips) += 1;
  }
  sel->inputs_sha256 = formats::Sha256Hex(inputs_key + plan->inputs_extra);
  for (ClipReport& r : plan->report) clip_reports->push_back(std::move(r));
  return Status::Ok();
}

// A single build's statistics over the training split (unless the dataset is complete: then its
// stats.h5 has them).
Status SingleStatistics(const formats::Config& config, const RunOptions& options, bool complete,
                        const Selected& sel, ShardPlan* plan) {
  StatsFile& stats = plan->stats;
  const int x_dim = stats.x.dims(), y_dim = stats.y.dims();
  stats.kind = "single";
  if (complete && ReadStatsFile(plan->dir + "/stats.h5", &stats).ok()) {
    plan->nx = stats.norm_x;
    plan->ny = stats.norm_y;
    return Status::Ok();
  }
  std::vector<features::ColumnStats> ax(1, features::ColumnStats(x_dim)), ay(1, features::ColumnStats(y_dim));
  if (Status s = AccumulateStats(config, options, sel, [&](std::size_t k) { return sel.is_val[k] ? -1 : 0; }, &ax, &ay);
      !s.ok()) {
    return s;
  }
  stats.x = ax[0];
  stats.y = ay[0];
  stats.norm_x = plan->nx = features::MakeNormalisation(stats.x, LayoutBlocks(sel.layout, "x"), config.stats);
  stats.norm_y = plan->ny = features::MakeNormalisation(stats.y, LayoutBlocks(sel.layout, "y"), config.stats);
  if (stats.x.count == 0) return Status::Error(ErrorKind::kBadInput, "the training split has no rows");
  return Status::Ok();
}

// The work directory's report gets the shard stage's part (every run); OUT/report.json is a
// copy of it, written with the dataset.
Status ReportShards(const formats::Config& config, const RunOptions& options, const Selected& sel,
                    const ShardPlan& plan, const std::vector<ClipReport>& clip_reports, const ShardResult& result) {
  std::int64_t train_rows = 0, val_rows = 0;
  std::set<std::string> val_groups;
  for (std::size_t k = 0; k < sel.clips.size(); ++k) {
    (sel.is_val[k] ? val_rows : train_rows) += sel.clips[k]->rows;
    if (sel.is_val[k]) val_groups.insert(OriginalId(plan.ids[k]));
  }
  const nlohmann::json summary = {{"train_rows", train_rows}, {"val_rows", val_rows},
                                  {"train_clips", result.train_clips}, {"val_clips", result.val_clips},
                                  {"groups", plan.groups.size()}, {"val_groups", val_groups.size()},
                                  {"zero_std_x", result.zero_std_x}, {"zero_std_y", result.zero_std_y}};
  return MergeReport(WorkReportPath(config, options), "shards", summary, clip_reports, false);
}

// Writes what `existing` lacks: nothing when complete; around intact shards, the statistics, the
// report and the manifest; else the whole dataset.
Status WriteWhatIsMissing(const formats::Config& config, const RunOptions& options, Existing existing,
                          const Selected& sel, ShardPlan* plan, ShardResult* result) {
  if (existing == Existing::kComplete) {
    result->up_to_date = true;
    return Status::Ok();
  }
  const std::string& dir = plan->dir;
  // From here on the directory is incomplete: the manifest goes first, and comes back last.
  std::error_code ec;
  fs::remove(dir + "/manifest.json", ec);
  if (!options.partitioned()) {
    if (Status s = WriteStatsFile(dir + "/stats.h5", plan->stats); !s.ok()) return s;
    if (Status s = formats::Sha256File(dir + "/stats.h5", &plan->stats_sha); !s.ok()) return s;
  }
  if (existing == Existing::kShardsIntact) {
    // The shards are this build's (same inputs, sizes as listed): only what is around them is
    // rewritten (the same statistics, recomputed), and unlisted shard-like files removed.
    std::set<std::string> listed;
    for (const ShardInfo& s : result->shards) listed.insert(s.name);
    result->stale_removed = RemoveStaleShards(dir, listed);
    if (Status s = WriteDatasetReport(WorkReportPath(config, options), dir); !s.ok()) return s;
    if (Status s = WriteDatasetManifest(dir, sel, plan->stats_name, plan->stats_sha, *result); !s.ok()) return s;
    result->up_to_date = true;
    result->repaired = true;
    return Status::Ok();
  }
  return WriteDataset(config, options, dir, sel, plan->nx, plan->ny, plan->stats_name, plan->stats_sha, result);
}

// The steps of RunShards up to the writing, for a directory with clips.
Status PlanAndWrite(const formats::Config& config, const RunOptions& options, Selected* sel, ShardPlan* plan,
                    ShardResult* result) {
  if (Status s = PrepareSelection(config, sel, plan, result); !s.ok()) return s;
  if (!options.partitioned()) {
    // Decided over the clips that have rows: a skipped clip takes no validation slot.
    sel->is_val = SplitClips(plan->ids, config.output.val_fraction, config.output.seed);
    const std::size_t n_val = ValidationGroupCount(plan->groups.size(), config.output.val_fraction);
    plan->stats.val_groups.assign(plan->groups.begin(), plan->groups.begin() + static_cast<std::ptrdiff_t>(n_val));
  } else {
    if (Status s = PartitionStatistics(config, options, sel, plan, result); !s.ok() || result->awaiting_merge) return s;
  }
  std::vector<ClipReport> clip_reports;
  if (Status s = MakeClipTable(config, sel, plan, &clip_reports, result); !s.ok()) return s;
  const Existing existing = options.force ? Existing::kNone : CheckExisting(plan->dir, sel->inputs_sha256, result);
  if (!options.partitioned()) {
    if (Status s = SingleStatistics(config, options, existing == Existing::kComplete, *sel, plan); !s.ok()) return s;
  }
  result->zero_std_x = plan->nx.zero_std_columns;
  result->zero_std_y = plan->ny.zero_std_columns;
  if (Status s = ReportShards(config, options, *sel, *plan, clip_reports, *result); !s.ok()) return s;
  return WriteWhatIsMissing(config, options, existing, *sel, plan, result);
}

}  // namespace

Status RunShards(const formats::Config& config, const RunOptions& options,
                 const std::vector<FeaturedClip>& featured, ShardResult* result) {
  const auto start = std::chrono::steady_clock::now();
  *result = ShardResult{};
  if (options.threads > 0) omp_set_num_threads(options.threads);
  ShardPlan plan;
  plan.dir = options.partitioned() ? config.output.dir + "/" + PartitionName(options) : config.output.dir;
  result->dir = plan.dir;
  result->temporary_removed = RemoveLeftovers(config, options, plan.dir);
  Selected sel;
  if (Status s = SelectClips(featured, options, &sel, &plan, result); !s.ok()) return s;
  if (sel.clips.empty()) {
    if (!options.partitioned()) return Status::Error(ErrorKind::kBadInput, "no clip has rows: nothing to shard");
    // A partition the hash gave no clip with rows: nothing to shard.
    result->empty_partition = true;
    if (Status s = WriteEmptyPartial(config, options, plan.dir); !s.ok()) return s;
    result->seconds = SecondsSince(start);
    return Status::Ok();
  }
  const Status s = PlanAndWrite(config, options, &sel, &plan, result);
  if (s.ok()) result->seconds = SecondsSince(start);
  return s;
}

}  // namespace mocapforge::pipeline
