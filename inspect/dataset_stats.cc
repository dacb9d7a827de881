#include "inspect/dataset_stats.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <utility>

#include <nlohmann/json.hpp>

#include "formats/file_io.h"
#include "formats/h5_file.h"
#include "formats/json_access.h"
#include "pipeline/dataset_files.h"

namespace mocapforge::inspect {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr std::uint64_t kDefaultBlockRows = 4096;

Status Bad(std::string message) { return Status::Error(ErrorKind::kBadInput, std::move(message)); }

// One manifest's shards, names prefixed with `prefix` ("" or "part-0-of-2/").
Status ReadManifest(const std::string& dir, const std::string& prefix, DatasetInfo* info) {
  const std::string path = dir + "/" + prefix + "manifest.json";
  pipeline::Manifest m;
  if (Status s = pipeline::ReadManifest(path, &m); !s.ok()) return s;
  for (const pipeline::ShardInfo& e : m.shards) {
    DatasetShard s;
    s.name = prefix + e.name;
    s.path = dir + "/" + s.name;
    s.split = e.split;
    s.rows = e.rows;
    s.bytes = e.bytes;
    (s.split == "train" ? info->train_rows : info->val_rows) += s.rows;
    info->bytes += s.bytes;
    info->shards.push_back(std::move(s));
  }
  info->manifests.push_back(path);
  return Status::Ok();
}

std::string ShapeText(const std::vector<std::uint64_t>& dims) {
  std::string s = "[";
  for (std::size_t i = 0; i < dims.size(); ++i) {
    if (i > 0) s += ',';
    s += std::to_string(dims[i]);
  }
  return s + "]";
}

// Per-column sums of one row block (first pass), then squared deviations (second pass).
struct BlockAccumulator {
  std::vector<std::uint64_t> count, nan, inf;
  std::vector<double> sum, m2, min, max;

  void Add(std::span<const double> values, std::uint64_t rows, int columns, std::vector<ValueStats>* out) {
    const std::size_t d = static_cast<std::size_t>(columns);
    count.assign(d, 0);
    nan.assign(d, 0);
    inf.assign(d, 0);
    sum.assign(d, 0.0);
    m2.assign(d, 0.0);
    min.assign(d, std::numeric_limits<double>::infinity());
    max.assign(d, -std::numeric_limits<double>::infinity());
    for (std::uint64_t r = 0; r < rows; ++r) {
      const double* row = values.data() + r * d;
      for (std::size_t c = 0; c < d; ++c) {
        const double v = row[c];
        if (std::isnan(v)) {
          ++nan[c];
        } else if (std::isinf(v)) {
          ++inf[c];
        } else {
          ++count[c];
          sum[c] += v;
          min[c] = std::min(min[c], v);
          max[c] = std::max(max[c], v);
        }
      }
    }
    for (std::size_t c = 0; c < d; ++c) sum[c] = count[c] > 0 ? sum[c] / static_cast<double>(count[c]) : 0.0;
    for (std::uint64_t r = 0; r < rows; ++r) {
      const double* row = values.data() + r * d;
      for (std::size_t c = 0; c < d; ++c) {
        const double v = row[c];
        if (std::isfinite(v)) m2[c] += (v - sum[c]) * (v - sum[c]);
      }
    }
    for (std::size_t c = 0; c < d; ++c) {
      ValueStats part;
      part.count = count[c];
      part.mean = sum[c];
      part.m2 = m2[c];
      part.min = min[c];
      part.max = max[c];
      part.nan = nan[c];
      part.inf = inf[c];
      (*out)[c].Merge(part);
    }
  }
};

features::Block PhaseBlock() {
  features::Block b;
  b.name = "phase";
  b.start = 0;
  b.stop = 1;
  b.shape = {1};
  b.norm = features::NormClass::kOther;
  b.description = "phase of frame i in cycles, [0, 1), not normalised";
  return b;
}

const std::vector<features::Block>& BlocksOf(const DatasetStats& stats, const SideStats& side,
                                             std::vector<features::Block>* scratch) {
  if (side.side == Side::kX) return stats.info.layout.x;
  if (side.side == Side::kY) return stats.info.layout.y;
  scratch->assign(1, PhaseBlock());
  return *scratch;
}

// JSON number, or null when not finite. The --json document keeps its keys in schema order.
using ojson = nlohmann::ordered_json;
ojson ONumber(double v) { return std::isfinite(v) ? ojson(v) : ojson(nullptr); }

std::string Num(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "-" : (v > 0 ? "inf" : "-inf");
  char buf[32];
  if (v == 0.0) return "0";
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string Signed(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.3g", v);
  return buf;
}

// "1338-1373, 1400" from sorted column indices.
std::string Ranges(const std::vector<int>& columns) {
  std::string s;
  for (std::size_t i = 0; i < columns.size();) {
    std::size_t j = i;
    while (j + 1 < columns.size() && columns[j + 1] == columns[j] + 1) ++j;
    if (!s.empty()) s += ", ";
    s += std::to_string(columns[i]);
    if (j > i) s += "-" + std::to_string(columns[j]);
    i = j + 1;
  }
  return s;
}

const char* SideTitle(Side side) {
  switch (side) {
    case Side::kX: return "X";
    case Side::kY: return "Y";
    case Side::kP: return "P";
  }
  return "?";
}

}  // namespace

bool ParseSplitSelection(std::string_view text, SplitSelection* split) {
  if (text == "train") *split = SplitSelection::kTrain;
  else if (text == "val") *split = SplitSelection::kVal;
  else if (text == "all") *split = SplitSelection::kAll;
  else return false;
  return true;
}

const char* SplitSelectionName(SplitSelection split) {
  switch (split) {
    case SplitSelection::kTrain: return "train";
    case SplitSelection::kVal: return "val";
    case SplitSelection::kAll: return "all";
  }
  return "?";
}

const char* SideName(Side side) {
  switch (side) {
    case Side::kX: return "x";
    case Side::kY: return "y";
    case Side::kP: return "p";
  }
  return "?";
}

// ---- the layout JSON ------------------------------------------------------------------------------

bool ParseLayoutJson(const std::string& text, features::Layout* layout, std::string* error) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    *error = "is not a JSON object";
    return false;
  }
  std::int64_t x_dim = 0, y_dim = 0;
  if (!formats::GetString(j, "name", &layout->name) || !formats::GetInt(j, "x_dim", &x_dim) || !formats::GetInt(j, "y_dim", &y_dim)) {
    *error = "has no name, x_dim and y_dim";
    return false;
  }
  const json* phase = formats::Field(j, "has_phase");
  layout->has_phase = phase != nullptr && phase->is_boolean() && phase->get<bool>();
  auto parse_side = [&](const char* side, std::int64_t dim, std::vector<features::Block>* out) {
    const json* list = formats::Field(j, side);
    if (list == nullptr || !list->is_array() || list->empty()) {
      *error = std::string("has no \"") + side + "\" block list";
      return false;
    }
    int next = 0;
    out->clear();
    for (std::size_t k = 0; k < list->size(); ++k) {
      const json& b = (*list)[k];
      features::Block block;
      std::int64_t start = -1, stop = -1;
      std::string norm;
      const std::string where = std::string(side) + "[" + std::to_string(k) + "]";
      if (!formats::GetString(b, "name", &block.name) || !formats::GetInt(b, "start", &start) || !formats::GetInt(b, "stop", &stop) ||
          start != next || stop <= start) {
        *error = where + " has no name or is not contiguous with the block before (start " + std::to_string(start) +
                 ", expected " + std::to_string(next) + ")";
        return false;
      }
      block.start = static_cast<int>(start);
      block.stop = static_cast<int>(stop);
      std::int64_t product = 1;
      if (const json* shape = formats::Field(b, "shape"); shape != nullptr && shape->is_array()) {
        for (const json& d : *shape) {
          if (!d.is_number_integer() || d.get<std::int64_t>() < 1) {
            product = -1;
            break;
          }
          block.shape.push_back(d.get<int>());
          product *= d.get<std::int64_t>();
        }
      }
      if (block.shape.empty() || product != stop - start) block.shape = {block.stop - block.start};
      (void)formats::GetString(b, "norm", &norm);
      block.norm = norm == "joint" ? features::NormClass::kJoint : features::NormClass::kOther;
      (void)formats::GetString(b, "description", &block.description);
      next = block.stop;
      out->push_back(std::move(block));
    }
    if (next != dim) {
      *error = std::string("the ") + side + " blocks end at column " + std::to_string(next) + ", but " + side +
               "_dim is " + std::to_string(dim);
      return false;
    }
    return true;
  };
  return parse_side("x", x_dim, &layout->x) && parse_side("y", y_dim, &layout->y);
}

// ---- opening a dataset ----------------------------------------------------------------------------

Status OpenDataset(const std::string& dir_in, DatasetInfo* info) {
  *info = DatasetInfo{};
  std::string dir = dir_in;
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  info->dir = dir;
  std::error_code ec;
  if (!fs::exists(dir, ec)) return Bad(dir + ": no such directory (expected a dataset directory, output.dir of a build)");
  if (!fs::is_directory(dir, ec)) return Bad(dir + ": not a directory (expected a dataset directory, output.dir of a build)");
  if (fs::exists(dir + "/manifest.json", ec)) {
    if (Status s = ReadManifest(dir, "", info); !s.ok()) return s;
  } else {
    std::set<std::string> parts;  // sorted
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      if (e.is_directory() && name.rfind("part-", 0) == 0 && fs::exists(e.path() / "manifest.json")) parts.insert(name);
    }
    if (parts.empty()) {
      return Bad(dir + "/manifest.json: missing: the dataset is incomplete (a build was interrupted or failed) or "
                       "this is not a dataset directory");
    }
    for (const std::string& p : parts) {
      if (Status s = ReadManifest(dir, p + "/", info); !s.ok()) return s;
    }
  }
  std::stable_sort(info->shards.begin(), info->shards.end(),
                   [](const DatasetShard& a, const DatasetShard& b) { return a.split == "train" && b.split == "val"; });
  if (info->shards.empty()) return Bad(info->manifests.front() + ": lists no shards");
  const DatasetShard& first = info->shards.front();
  std::unique_ptr<formats::H5Reader> reader;
  if (Status s = formats::H5Reader::Open(first.path, &reader); !s.ok()) return Bad(s.message());
  std::string format;
  if (!reader->GetAttribute("/", "format", &format).ok() || format != "mocapforge-shard") {
    return Bad(first.path + ": format attribute is not \"mocapforge-shard\"");
  }
  if (Status s = reader->GetAttribute("/", "layout", &info->layout_json); !s.ok()) return Bad(s.message());
  (void)reader->GetAttribute("/", "clips", &info->clips_json);
  (void)reader->GetAttribute("/", "config", &info->config_toml);
  (void)reader->GetAttribute("/", "version", &info->version);
  std::string error;
  if (!ParseLayoutJson(info->layout_json, &info->layout, &error)) return Bad(first.path + ": layout attribute " + error);
  return Status::Ok();
}

// ---- row blocks -----------------------------------------------------------------------------------

Status ForEachRowBlock(const DatasetInfo& info, const RowReadOptions& options,
                       const std::function<Status(const RowBlock&)>& fn) {
  std::vector<float> chunk, mean, std;
  std::vector<double> values;
  std::vector<std::uint64_t> dims;
  struct SideSpec {
    Side side;
    const char* data;
    const char* mean;
    const char* std;
    int columns;
  };
  std::vector<SideSpec> sides = {{Side::kX, "/X", "/norm/X_mean", "/norm/X_std", info.layout.x_dim()},
                                 {Side::kY, "/Y", "/norm/Y_mean", "/norm/Y_std", info.layout.y_dim()}};
  if (info.layout.has_phase) sides.push_back({Side::kP, "/P", nullptr, nullptr, 1});
  for (const DatasetShard& shard : info.shards) {
    if (options.split != SplitSelection::kAll && shard.split != SplitSelectionName(options.split)) continue;
    std::unique_ptr<formats::H5Reader> reader;
    if (Status s = formats::H5Reader::Open(shard.path, &reader); !s.ok()) return Bad(s.message());
    std::string layout;
    if (Status s = reader->GetAttribute("/", "layout", &layout); !s.ok()) return Bad(s.message());
    if (layout != info.layout_json) {
      return Bad(shard.path + ": its layout attribute differs from that of " + info.shards.front().path +
                 " (shards of two builds?)");
    }
    for (const SideSpec& spec : sides) {
      if (Status s = reader->Shape(spec.data, &dims); !s.ok()) return Bad(s.message());
      const std::vector<std::uint64_t> want =
          spec.side == Side::kP ? std::vector<std::uint64_t>{static_cast<std::uint64_t>(shard.rows)}
                                : std::vector<std::uint64_t>{static_cast<std::uint64_t>(shard.rows),
                                                             static_cast<std::uint64_t>(spec.columns)};
      if (dims != want) {
        return Bad(shard.path + ": " + spec.data + " has shape " + ShapeText(dims) + ", expected " + ShapeText(want) +
                   " (rows from the manifest, columns from the layout; run mocapforge verify)");
      }
      const bool raw = options.raw && spec.mean != nullptr;
      if (raw) {
        std::vector<std::uint64_t> d;
        if (Status s = reader->ReadFloat32(spec.mean, &mean, &d); !s.ok()) return Bad(s.message());
        if (Status s = reader->ReadFloat32(spec.std, &std, &d); !s.ok()) return Bad(s.message());
        if (mean.size() != static_cast<std::size_t>(spec.columns) || std.size() != mean.size()) {
          return Bad(shard.path + ": " + spec.mean + " or " + spec.std + " does not have " +
                     std::to_string(spec.columns) + " values");
        }
      }
      std::uint64_t block_rows = options.block_rows;
      if (block_rows == 0) {
        if (Status s = reader->ChunkRows(spec.data, &block_rows); !s.ok()) return Bad(s.message());
        if (block_rows == 0) block_rows = kDefaultBlockRows;
      }
      const std::uint64_t rows = static_cast<std::uint64_t>(shard.rows);
      const std::size_t d = static_cast<std::size_t>(spec.columns);
      for (std::uint64_t first = 0; first < rows; first += block_rows) {
        const std::uint64_t n = std::min(block_rows, rows - first);
        if (Status s = reader->ReadFloat32Rows(spec.data, first, n, &chunk); !s.ok()) return Bad(s.message());
        values.resize(chunk.size());
        if (raw) {
          // The inverse of (x - mean) / std (docs/format.md), in double.
          for (std::size_t i = 0; i < chunk.size(); ++i) {
            const std::size_t c = i % d;
            values[i] = static_cast<double>(chunk[i]) * static_cast<double>(std[c]) + static_cast<double>(mean[c]);
          }
        } else {
          std::copy(chunk.begin(), chunk.end(), values.begin());
        }
        RowBlock block;
        block.side = spec.side;
        block.shard = &shard;
        block.first_row = first;
        block.rows = n;
        block.columns = spec.columns;
        block.values = values;
        if (Status s = fn(block); !s.ok()) return s;
      }
    }
  }
  return Status::Ok();
}

// ---- statistics -----------------------------------------------------------------------------------

double ValueStats::Std() const {
  if (count == 0) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt(m2 / static_cast<double>(count));
}

void ValueStats::Merge(const ValueStats& other) {
  nan += other.nan;
  inf += other.inf;
  if (other.count == 0) return;
  if (count == 0) {
    count = other.count;
    mean = other.mean;
    m2 = other.m2;
    min = other.min;
    max = other.max;
    return;
  }
  const double na = static_cast<double>(count), nb = static_cast<double>(other.count);
  const double n = na + nb;
  const double delta = other.mean - mean;
  mean += delta * nb / n;
  m2 += other.m2 + delta * delta * na * nb / n;
  count += other.count;
  min = std::min(min, other.min);
  max = std::max(max, other.max);
}

Status ComputeDatasetStats(const std::string& dir, const DatasetStatsOptions& options, DatasetStats* stats) {
  DatasetInfo info;
  if (Status s = OpenDataset(dir, &info); !s.ok()) return s;
  return ComputeDatasetStats(info, options, stats);
}

Status ComputeDatasetStats(const DatasetInfo& info, const DatasetStatsOptions& options, DatasetStats* stats) {
  *stats = DatasetStats{};
  stats->info = info;
  stats->options = options;
  for (const DatasetShard& s : info.shards) {
    if (options.split != SplitSelection::kAll && s.split != SplitSelectionName(options.split)) continue;
    ++stats->shards;
    stats->rows += s.rows;
  }
  if (stats->rows == 0) {
    return Bad(info.dir + ": the " + std::string(SplitSelectionName(options.split)) + " split has no rows (" +
               std::to_string(info.train_rows) + " train rows, " + std::to_string(info.val_rows) +
               " val rows; choose another with --split)");
  }
  stats->sides.push_back({Side::kX, std::vector<ValueStats>(static_cast<std::size_t>(info.layout.x_dim())), {}});
  stats->sides.push_back({Side::kY, std::vector<ValueStats>(static_cast<std::size_t>(info.layout.y_dim())), {}});
  if (info.layout.has_phase) stats->sides.push_back({Side::kP, std::vector<ValueStats>(1), {}});
  BlockAccumulator acc;
  RowReadOptions read;
  read.split = options.split;
  read.raw = options.raw;
  read.block_rows = options.block_rows;
  const Status status = ForEachRowBlock(info, read, [&](const RowBlock& b) {
    acc.Add(b.values, b.rows, b.columns, &stats->sides[static_cast<std::size_t>(b.side)].columns);
    return Status::Ok();
  });
  if (!status.ok()) return status;
  std::vector<features::Block> scratch;
  for (SideStats& side : stats->sides) {
    for (const features::Block& block : BlocksOf(*stats, side, &scratch)) {
      BlockStats b;
      b.block = block;
      double std_sum = 0.0;
      int std_count = 0;
      for (int c = block.start; c < block.stop; ++c) {
        const ValueStats& col = side.columns[static_cast<std::size_t>(c)];
        b.values.Merge(col);
        if (col.count > 0) {
          std_sum += col.Std();
          ++std_count;
          if (col.Std() < options.zero_std) b.zero_std_columns.push_back(c);
        }
      }
      b.mean_column_std = std_count > 0 ? std_sum / std_count : std::numeric_limits<double>::quiet_NaN();
      side.blocks.push_back(std::move(b));
    }
  }
  return Status::Ok();
}

// ---- comparison -----------------------------------------------------------------------------------

DatasetComparison CompareDatasetStats(const DatasetStats& reference, const DatasetStats& stats) {
  DatasetComparison out;
  const double floor = reference.options.zero_std;
  for (const SideStats& ref_side : reference.sides) {
    const SideStats* side = nullptr;
    for (const SideStats& s : stats.sides) {
      if (s.side == ref_side.side) side = &s;
    }
    for (const BlockStats& rb : ref_side.blocks) {
      const std::string label = std::string(SideName(ref_side.side)) + "/" + rb.block.name;
      const BlockStats* ob = nullptr;
      if (side != nullptr) {
        for (const BlockStats& b : side->blocks) {
          if (b.block.name == rb.block.name) ob = &b;
        }
      }
      if (ob == nullptr) {
        out.unmatched.push_back(label + ": only in the reference");
        continue;
      }
      if (ob->block.size() != rb.block.size()) {
        out.unmatched.push_back(label + ": " + std::to_string(ob->block.size()) + " columns, the reference has " +
                                std::to_string(rb.block.size()));
        continue;
      }
      BlockShift shift;
      shift.side = ref_side.side;
      shift.name = rb.block.name;
      shift.columns = rb.block.size();
      const double pooled = rb.values.Std();
      const double block_scale = std::isfinite(pooled) && pooled >= floor ? pooled : 1.0;
      if (rb.values.count > 0 && ob->values.count > 0) {
        shift.mean_shift = (ob->values.mean - rb.values.mean) / block_scale;
        shift.std_shift = (ob->values.Std() - pooled) / block_scale;
      }
      for (int k = 0; k < rb.block.size(); ++k) {
        const ValueStats& r = ref_side.columns[static_cast<std::size_t>(rb.block.start + k)];
        const ValueStats& o = side->columns[static_cast<std::size_t>(ob->block.start + k)];
        if (r.count == 0 || o.count == 0) continue;
        const double scale = r.Std() >= floor ? r.Std() : block_scale;
        const double dm = (o.mean - r.mean) / scale;
        const double ds = (o.Std() - r.Std()) / scale;
        if (std::fabs(dm) > std::fabs(shift.max_mean_shift) || shift.max_mean_column < 0) {
          shift.max_mean_shift = dm;
          shift.max_mean_column = rb.block.start + k;
        }
        if (std::fabs(ds) > std::fabs(shift.max_std_shift) || shift.max_std_column < 0) {
          shift.max_std_shift = ds;
          shift.max_std_column = rb.block.start + k;
        }
      }
      shift.score = std::max({std::fabs(shift.mean_shift), std::fabs(shift.std_shift),
                              std::fabs(shift.max_mean_shift), std::fabs(shift.max_std_shift)});
      out.blocks.push_back(std::move(shift));
    }
  }
  for (const SideStats& side : stats.sides) {
    for (const BlockStats& b : side.blocks) {
      bool found = false;
      for (const SideStats& rs : reference.sides) {
        if (rs.side != side.side) continue;
        for (const BlockStats& rb : rs.blocks) found = found || rb.block.name == b.block.name;
      }
      if (!found) out.unmatched.push_back(std::string(SideName(side.side)) + "/" + b.block.name + ": not in the reference");
    }
  }
  std::stable_sort(out.blocks.begin(), out.blocks.end(),
                   [](const BlockShift& a, const BlockShift& b) { return a.score > b.score; });
  return out;
}

// ---- output ---------------------------------------------------------------------------------------

std::string ColumnName(const std::vector<features::Block>& blocks, int column) {
  for (const features::Block& b : blocks) {
    if (column < b.start || column >= b.stop) continue;
    int k = column - b.start;
    std::vector<int> index(b.shape.size(), 0);
    for (std::size_t a = b.shape.size(); a-- > 0;) {
      index[a] = k % b.shape[a];
      k /= b.shape[a];
    }
    std::string s = b.name + "[";
    for (std::size_t a = 0; a < index.size(); ++a) {
      if (a > 0) s += ',';
      s += std::to_string(index[a]);
    }
    return s + "]";
  }
  return "column " + std::to_string(column);
}

std::string DatasetStatsToJson(const DatasetStats& stats, const DatasetStats* reference,
                               const DatasetComparison* comparison) {
  const DatasetInfo& info = stats.info;
  ojson shards = ojson::array();
  for (const DatasetShard& s : info.shards) {
    if (stats.options.split != SplitSelection::kAll && s.split != SplitSelectionName(stats.options.split)) continue;
    shards.push_back(s.name);
  }
  ojson j = {{"format", "mocapforge-dataset-stats"},
            {"format_version", kDatasetStatsFormatVersion},
            {"dir", info.dir},
            {"split", SplitSelectionName(stats.options.split)},
            {"values", stats.options.raw ? "raw" : "normalised"},
            {"zero_std_threshold", stats.options.zero_std},
            {"shards", shards},
            {"rows", stats.rows},
            {"layout",
             {{"name", info.layout.name},
              {"x_dim", info.layout.x_dim()},
              {"y_dim", info.layout.y_dim()},
              {"has_phase", info.layout.has_phase}}}};
  std::vector<features::Block> scratch;
  for (const SideStats& side : stats.sides) {
    ojson blocks = ojson::array();
    for (const BlockStats& b : side.blocks) {
      blocks.push_back({{"name", b.block.name},
                        {"start", b.block.start},
                        {"stop", b.block.stop},
                        {"shape", b.block.shape},
                        {"norm", b.block.norm == features::NormClass::kJoint ? "joint" : "other"},
                        {"count", b.values.count},
                        {"mean", ONumber(b.values.mean)},
                        {"std", ONumber(b.values.Std())},
                        {"min", ONumber(b.values.min)},
                        {"max", ONumber(b.values.max)},
                        {"nan", b.values.nan},
                        {"inf", b.values.inf},
                        {"mean_column_std", ONumber(b.mean_column_std)},
                        {"zero_std_columns", b.zero_std_columns}});
    }
    ojson count = ojson::array(), mean = ojson::array(), std = ojson::array(), min = ojson::array(),
         max = ojson::array(), nan = ojson::array(), inf = ojson::array();
    ojson zero = ojson::array();
    for (std::size_t c = 0; c < side.columns.size(); ++c) {
      const ValueStats& v = side.columns[c];
      count.push_back(v.count);
      mean.push_back(v.count > 0 ? ONumber(v.mean) : ojson(nullptr));
      std.push_back(ONumber(v.Std()));
      min.push_back(ONumber(v.min));
      max.push_back(ONumber(v.max));
      nan.push_back(v.nan);
      inf.push_back(v.inf);
    }
    for (const BlockStats& b : side.blocks) {
      for (int c : b.zero_std_columns) zero.push_back(c);
    }
    j[SideName(side.side)] = {{"columns", side.columns.size()},
                              {"blocks", blocks},
                              {"zero_std_columns", zero},
                              {"column_stats",
                               {{"count", count},
                                {"mean", mean},
                                {"std", std},
                                {"min", min},
                                {"max", max},
                                {"nan", nan},
                                {"inf", inf}}}};
  }
  if (reference != nullptr && comparison != nullptr) {
    ojson blocks = ojson::array();
    for (const BlockShift& s : comparison->blocks) {
      blocks.push_back({{"side", SideName(s.side)},
                        {"name", s.name},
                        {"columns", s.columns},
                        {"score", ONumber(s.score)},
                        {"mean_shift", ONumber(s.mean_shift)},
                        {"std_shift", ONumber(s.std_shift)},
                        {"max_mean_shift", ONumber(s.max_mean_shift)},
                        {"max_mean_column", s.max_mean_column},
                        {"max_std_shift", ONumber(s.max_std_shift)},
                        {"max_std_column", s.max_std_column}});
    }
    j["against"] = {{"dir", reference->info.dir},
                    {"split", SplitSelectionName(reference->options.split)},
                    {"values", reference->options.raw ? "raw" : "normalised"},
                    {"rows", reference->rows},
                    {"blocks", blocks},
                    {"unmatched", comparison->unmatched}};
  }
  return j.dump(2) + "\n";
}

std::string FormatDatasetStats(const DatasetStats& stats, bool columns) {
  const DatasetInfo& info = stats.info;
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "stats of %s: %s split, %d shard%s, %lld rows; layout %s (X %d, Y %d columns%s)\n",
                info.dir.c_str(), SplitSelectionName(stats.options.split), stats.shards, stats.shards == 1 ? "" : "s",
                static_cast<long long>(stats.rows), info.layout.name.c_str(), info.layout.x_dim(), info.layout.y_dim(),
                info.layout.has_phase ? ", P" : "");
  out += line;
  out += stats.options.raw ? "values: raw (feature units, un-normalised with /norm: stored * std + mean)\n"
                           : "values: as stored (normalised: (x - mean) / std with /norm; --raw for feature units)\n";
  std::vector<features::Block> scratch;
  for (const SideStats& side : stats.sides) {
    const std::vector<features::Block>& blocks = BlocksOf(stats, side, &scratch);
    out += "\n";
    std::snprintf(line, sizeof line, "%-22s %-9s %10s %10s %10s %10s %6s %6s %8s\n", SideTitle(side.side), "shape",
                  "mean", "std", "min", "max", "nan", "inf", "zero-std");
    out += line;
    std::vector<int> zero;
    for (const BlockStats& b : side.blocks) {
      std::string shape;
      for (std::size_t a = 0; a < b.block.shape.size(); ++a) {
        if (a > 0) shape += 'x';
        shape += std::to_string(b.block.shape[a]);
      }
      std::snprintf(line, sizeof line, "%-22s %-9s %10s %10s %10s %10s %6llu %6llu %8zu\n", b.block.name.c_str(),
                    shape.c_str(), Num(b.values.mean).c_str(), Num(b.values.Std()).c_str(), Num(b.values.min).c_str(),
                    Num(b.values.max).c_str(), static_cast<unsigned long long>(b.values.nan),
                    static_cast<unsigned long long>(b.values.inf), b.zero_std_columns.size());
      out += line;
      zero.insert(zero.end(), b.zero_std_columns.begin(), b.zero_std_columns.end());
    }
    if (!zero.empty()) {
      // Wrapped at 100 characters, continuation lines indented.
      std::string text = std::to_string(zero.size()) + " zero-std " + SideTitle(side.side) +
                         (zero.size() == 1 ? " column (std < " : " columns (std < ") +
                         Num(stats.options.zero_std) + "):";
      std::size_t line_start = 0;
      const std::string ranges = Ranges(zero);
      std::size_t p = 0;
      while (p < ranges.size()) {
        std::size_t q = ranges.find(", ", p);
        const std::string item = ranges.substr(p, q == std::string::npos ? std::string::npos : q - p + 1);
        if (text.size() - line_start + 1 + item.size() > 100) {
          text += "\n ";
          line_start = text.size() - 1;
        }
        text += " " + item;
        p = q == std::string::npos ? ranges.size() : q + 2;
      }
      out += text + "\n";
    }
    if (!columns) continue;
    out += "\n";
    std::snprintf(line, sizeof line, "%6s %-27s %7s %10s %10s %10s %10s %6s %6s\n", "column", "name", "count", "mean",
                  "std", "min", "max", "nan", "inf");
    out += line;
    for (std::size_t c = 0; c < side.columns.size(); ++c) {
      const ValueStats& v = side.columns[c];
      std::snprintf(line, sizeof line, "%6zu %-27s %7llu %10s %10s %10s %10s %6llu %6llu\n", c,
                    ColumnName(blocks, static_cast<int>(c)).c_str(), static_cast<unsigned long long>(v.count),
                    v.count > 0 ? Num(v.mean).c_str() : "-", Num(v.Std()).c_str(), Num(v.min).c_str(),
                    Num(v.max).c_str(), static_cast<unsigned long long>(v.nan),
                    static_cast<unsigned long long>(v.inf));
      out += line;
    }
  }
  return out;
}

std::string FormatComparison(const DatasetStats& reference, const DatasetComparison& comparison, int limit) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line,
                "\nmoved most against %s (%s split, %lld rows), %s values, in units of the reference std:\n",
                reference.info.dir.c_str(), SplitSelectionName(reference.options.split),
                static_cast<long long>(reference.rows), reference.options.raw ? "raw" : "normalised");
  out += line;
  std::snprintf(line, sizeof line, "%-26s %8s %9s %9s  %s\n", "block", "score", "mean", "std",
                "column that moved most");
  out += line;
  int shown = 0;
  for (const BlockShift& s : comparison.blocks) {
    if (limit > 0 && shown++ >= limit) break;
    std::vector<features::Block> list;
    if (s.side == Side::kX) list = reference.info.layout.x;
    else if (s.side == Side::kY) list = reference.info.layout.y;
    else list = {PhaseBlock()};
    std::string detail = "-";
    const bool by_mean = std::fabs(s.max_mean_shift) >= std::fabs(s.max_std_shift);
    const double shift = by_mean ? s.max_mean_shift : s.max_std_shift;
    const int column = by_mean ? s.max_mean_column : s.max_std_column;
    if (column >= 0 && shift != 0.0) {
      detail = ColumnName(list, column) + (by_mean ? " mean " : " std ") + Signed(shift);
    }
    std::snprintf(line, sizeof line, "%-26s %8s %9s %9s  %s\n",
                  (std::string(SideTitle(s.side)) + "/" + s.name).c_str(), Num(s.score).c_str(),
                  Signed(s.mean_shift).c_str(), Signed(s.std_shift).c_str(), detail.c_str());
    out += line;
  }
  for (const std::string& u : comparison.unmatched) out += "not compared: " + u + "\n";
  return out;
}

}  // namespace mocapforge::inspect
