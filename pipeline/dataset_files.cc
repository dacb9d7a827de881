#include "pipeline/dataset_files.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <set>

#include <nlohmann/json.hpp>

#include "formats/file_io.h"
#include "formats/h5_file.h"
#include "formats/json_access.h"

namespace mocapforge::pipeline {
namespace fs = std::filesystem;
using nlohmann::json;

// ---- shard names ------------------------------------------------------------------------------

std::string ShardName(bool val, int index) {
  char name[64];
  std::snprintf(name, sizeof name, "%s-%05d.h5", val ? "val" : "train", index);
  return name;
}

bool IsShardName(const std::string& name, std::string* split) {
  for (const char* prefix : {"train-", "val-"}) {
    const std::size_t p = std::strlen(prefix);
    if (name.size() <= p + 3 || name.compare(0, p, prefix) != 0) continue;
    if (name.compare(name.size() - 3, 3, ".h5") != 0) continue;
    const std::string digits = name.substr(p, name.size() - p - 3);
    if (digits.empty()) return false;
    for (char c : digits) {
      if (c < '0' || c > '9') return false;
    }
    split->assign(prefix, p - 1);
    return true;
  }
  return false;
}

bool LooksLikeShard(const std::string& name) {
  return (name.rfind("train-", 0) == 0 || name.rfind("val-", 0) == 0) && fs::path(name).extension() == ".h5";
}

// ---- manifest.json ----------------------------------------------------------------------------

namespace {

bool IsHex64(const std::string& s) {
  if (s.size() != 64) return false;
  for (char c : s) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

// The JSON text of object[key], or "missing".
std::string Found(const json& object, const char* key) {
  const json* f = formats::Field(object, key);
  return f != nullptr ? f->dump() : std::string("missing");
}

// An optional string field: absent is fine, another type is a problem.
void OptionalString(const json& object, const char* key, const std::string& where, std::string* out,
                    std::vector<std::string>* problems) {
  if (formats::Field(object, key) != nullptr && !formats::GetString(object, key, out)) {
    problems->push_back(where + key + " is not a string");
  }
}

void OptionalInt(const json& object, const char* key, const std::string& where, std::int64_t* out,
                 std::vector<std::string>* problems) {
  if (formats::Field(object, key) != nullptr && !formats::GetInt(object, key, out)) {
    problems->push_back(where + key + " is not an integer");
  }
}

// One entry of the shard list; false when it is left out (no shard name, or listed twice).
bool ParseShardEntry(const json& e, std::size_t k, std::set<std::string>* names, ShardInfo* s,
                     std::vector<std::string>* problems) {
  const std::string where = "shards[" + std::to_string(k) + "]";
  std::string split_of_name;
  if (!formats::GetString(e, "name", &s->name) || !IsShardName(s->name, &split_of_name)) {
    problems->push_back(where + ": name " + Found(e, "name") +
                        " is not a shard file name (train-NNNNN.h5 or val-NNNNN.h5)");
    return false;
  }
  if (!names->insert(s->name).second) {
    problems->push_back(where + ": " + s->name + " is listed twice");
    return false;
  }
  if (!formats::GetString(e, "split", &s->split) || s->split != split_of_name) {
    problems->push_back(where + ": split of " + s->name + " is " + Found(e, "split") + ", expected \"" +
                        split_of_name + "\"");
    s->split = split_of_name;
  }
  s->rows = s->bytes = -1;
  if (!formats::GetInt(e, "rows", &s->rows) || s->rows < 0) problems->push_back(where + ": " + s->name + " has no row count");
  if (!formats::GetString(e, "sha256", &s->sha256) || !IsHex64(s->sha256)) {
    problems->push_back(where + ": " + s->name + " has no sha256 (64 lowercase hex digits)");
  }
  if (!formats::GetInt(e, "bytes", &s->bytes) || s->bytes < 0) problems->push_back(where + ": " + s->name + " has no byte size");
  return true;
}

void ParseTotals(const json& m, Manifest* out, std::vector<std::string>* problems) {
  const json* totals = formats::Field(m, "totals");
  out->train_rows = out->val_rows = out->total_shards = -1;
  if (totals == nullptr || !formats::GetInt(*totals, "train_rows", &out->train_rows) ||
      !formats::GetInt(*totals, "val_rows", &out->val_rows) || !formats::GetInt(*totals, "shards", &out->total_shards)) {
    out->train_rows = out->val_rows = out->total_shards = -1;
    problems->push_back("totals has no integer train_rows, val_rows and shards");
    return;
  }
  out->totals_read = true;
  OptionalInt(*totals, "train_clips", "totals.", &out->train_clips, problems);
  OptionalInt(*totals, "val_clips", "totals.", &out->val_clips, problems);
  OptionalInt(*totals, "bytes", "totals.", &out->bytes, problems);
}

}  // namespace

bool ParseManifest(std::string_view text, Manifest* out, std::vector<std::string>* problems) {
  *out = Manifest{};
  const json m = json::parse(text, nullptr, false);
  if (m.is_discarded() || !m.is_object()) {
    problems->push_back("is not a JSON object");
    return false;
  }
  std::string format;
  std::int64_t version = 0;
  if (!formats::GetString(m, "format", &format) || format != "mocapforge-dataset") {
    problems->push_back("format is " + Found(m, "format") + ", expected \"mocapforge-dataset\"");
    return false;
  }
  if (!formats::GetInt(m, "format_version", &version) || version != kShardFormatVersion) {
    problems->push_back("format_version is " + Found(m, "format_version") + ", expected " +
                        std::to_string(kShardFormatVersion));
    return false;
  }
  out->format_version = static_cast<int>(version);
  OptionalString(m, "version", "", &out->version, problems);
  OptionalString(m, "config_sha256", "", &out->config_sha256, problems);
  OptionalString(m, "inputs_sha256", "", &out->inputs_sha256, problems);
  const json* layout = formats::Field(m, "layout");
  if (layout == nullptr || !formats::GetInt(*layout, "x_dim", &out->x_dim) || !formats::GetInt(*layout, "y_dim", &out->y_dim)) {
    out->x_dim = out->y_dim = -1;
    problems->push_back("layout has no integer x_dim and y_dim");
  } else {
    (void)formats::GetString(*layout, "name", &out->layout_name);
  }
  const json* stats = formats::Field(m, "stats");
  if (stats == nullptr || !formats::GetString(*stats, "name", &out->stats_name) ||
      !formats::GetString(*stats, "sha256", &out->stats_sha256)) {
    problems->push_back("stats has no name and sha256");
    out->stats_name.clear();
  }
  const json* shards = formats::Field(m, "shards");
  if (shards == nullptr || !shards->is_array()) {
    problems->push_back("shards is not a list");
    return false;
  }
  std::set<std::string> names;
  for (std::size_t k = 0; k < shards->size(); ++k) {
    ShardInfo s;
    if (ParseShardEntry((*shards)[k], k, &names, &s, problems)) out->shards.push_back(std::move(s));
  }
  out->shard_entries = static_cast<std::int64_t>(shards->size());
  if (shards->empty()) problems->push_back("lists no shards");
  ParseTotals(m, out, problems);
  return true;
}

bool ReadManifest(const std::string& path, Manifest* m, std::vector<std::string>* problems) {
  std::string text;
  if (!formats::ReadFileInto(path, &text).ok()) {
    *m = Manifest{};
    problems->push_back("cannot be read");
    return false;
  }
  return ParseManifest(text, m, problems);
}

Status ReadManifest(const std::string& path, Manifest* m) {
  std::vector<std::string> problems;
  if (!ReadManifest(path, m, &problems) || !problems.empty()) {
    return Status::Error(ErrorKind::kBadInput, path + ": " + problems.front());
  }
  return Status::Ok();
}

std::string ManifestText(const Manifest& m) {
  json shards = json::array();
  for (const ShardInfo& s : m.shards) {
    shards.push_back({{"name", s.name}, {"split", s.split}, {"rows", s.rows}, {"sha256", s.sha256}, {"bytes", s.bytes}});
  }
  const json manifest = {
      {"format", "mocapforge-dataset"},
      {"format_version", m.format_version},
      {"version", m.version},
      {"config_sha256", m.config_sha256},
      {"inputs_sha256", m.inputs_sha256},
      {"layout", {{"name", m.layout_name}, {"x_dim", m.x_dim}, {"y_dim", m.y_dim}}},
      {"stats", {{"name", m.stats_name}, {"sha256", m.stats_sha256}}},
      {"shards", shards},
      {"totals", {{"train_rows", m.train_rows}, {"val_rows", m.val_rows}, {"train_clips", m.train_clips},
                  {"val_clips", m.val_clips}, {"shards", m.total_shards}, {"bytes", m.bytes}}}};
  return manifest.dump(2) + "\n";
}

Status WriteManifest(const std::string& path, const Manifest& m) { return formats::WriteFileAtomic(path, ManifestText(m)); }

// ---- the layout JSON ---------------------------------------------------------------------------

std::vector<features::Block> LayoutBlocks(const json& layout, const char* side) {
  std::vector<features::Block> blocks;
  const json* list = formats::Field(layout, side);
  if (list == nullptr || !list->is_array()) return blocks;
  for (const json& b : *list) {
    features::Block block;
    std::int64_t start = 0, stop = 0;
    std::string norm;
    (void)formats::GetString(b, "name", &block.name);
    (void)formats::GetInt(b, "start", &start);
    (void)formats::GetInt(b, "stop", &stop);
    block.start = static_cast<int>(start);
    block.stop = static_cast<int>(stop);
    if (const json* shape = formats::Field(b, "shape"); shape != nullptr && shape->is_array()) {
      for (const json& d : *shape) {
        if (d.is_number_integer()) block.shape.push_back(d.get<int>());
      }
    }
    (void)formats::GetString(b, "norm", &norm);
    block.norm = norm == "joint" ? features::NormClass::kJoint : features::NormClass::kOther;
    if (const json* groups = formats::Field(b, "channel_groups"); groups != nullptr && groups->is_array()) {
      for (const json& g : *groups) {
        std::vector<int> group;
        if (g.is_array()) {
          for (const json& c : g) {
            if (c.is_number_integer()) group.push_back(c.get<int>());
          }
        }
        block.channel_groups.push_back(std::move(group));
      }
    }
    blocks.push_back(std::move(block));
  }
  return blocks;
}

// ---- stats.h5 ---------------------------------------------------------------------------------

namespace {

Status WriteSide(formats::H5Writer* w, const std::string& g, const features::ColumnStats& cs,
                 const features::Normalisation& nm) {
  const std::uint64_t d[] = {static_cast<std::uint64_t>(cs.dims())};
  const std::uint64_t one[] = {1};
  const double count[] = {static_cast<double>(cs.count)};
  std::vector<std::int32_t> zero(nm.zero_std_columns.begin(), nm.zero_std_columns.end());
  const std::uint64_t dz[] = {zero.size()};
  for (Status s : {w->WriteFloat64(g + "/count", count, one), w->WriteFloat64(g + "/mean", cs.mean, d),
                   w->WriteFloat64(g + "/m2", cs.m2, d), w->WriteFloat32(g + "/std", nm.std, d),
                   w->WriteFloat32(g + "/mean_used", nm.mean, d), w->WriteInt32(g + "/zero_std_columns", zero, dz)}) {
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

// /candidates/<side>/count [C], mean and m2 [C, D]: one accumulator per candidate group.
Status WriteCandidates(formats::H5Writer* w, const std::string& g, const std::vector<features::ColumnStats>& list,
                       int dims) {
  std::vector<double> count, mean, m2;
  for (const features::ColumnStats& cs : list) {
    count.push_back(static_cast<double>(cs.count));
    mean.insert(mean.end(), cs.mean.begin(), cs.mean.end());
    m2.insert(m2.end(), cs.m2.begin(), cs.m2.end());
  }
  const std::uint64_t d1[] = {list.size()};
  const std::uint64_t d2[] = {list.size(), static_cast<std::uint64_t>(dims)};
  for (Status s : {w->WriteFloat64(g + "/count", count, d1), w->WriteFloat64(g + "/mean", mean, d2),
                   w->WriteFloat64(g + "/m2", m2, d2)}) {
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

Status ReadCandidates(const formats::H5Reader& r, const std::string& path, const std::string& g, std::size_t n,
                      int dims, std::vector<features::ColumnStats>* list) {
  std::vector<double> count, mean, m2;
  std::vector<std::uint64_t> d;
  for (Status s : {r.ReadFloat64(g + "/count", &count, &d), r.ReadFloat64(g + "/mean", &mean, &d),
                   r.ReadFloat64(g + "/m2", &m2, &d)}) {
    if (!s.ok()) return s;
  }
  const std::size_t width = static_cast<std::size_t>(dims);
  if (count.size() != n || mean.size() != n * width || m2.size() != n * width) {
    return Status::Error(ErrorKind::kBadInput, path + ": " + g + " does not hold one accumulator per candidate");
  }
  list->assign(n, features::ColumnStats(dims));
  for (std::size_t k = 0; k < n; ++k) {
    (*list)[k].count = static_cast<std::uint64_t>(count[k]);
    std::copy_n(mean.begin() + static_cast<std::ptrdiff_t>(k * width), width, (*list)[k].mean.begin());
    std::copy_n(m2.begin() + static_cast<std::ptrdiff_t>(k * width), width, (*list)[k].m2.begin());
  }
  return Status::Ok();
}

}  // namespace

Status WriteStatsFile(const std::string& path, const StatsFile& st) {
  std::unique_ptr<formats::H5Writer> w;
  if (Status s = formats::H5Writer::Create(path, &w); !s.ok()) return s;
  if (Status s = WriteSide(w.get(), "/X", st.x, st.norm_x); !s.ok()) return s;
  if (Status s = WriteSide(w.get(), "/Y", st.y, st.norm_y); !s.ok()) return s;
  for (Status s : {w->SetAttribute("/", "format", std::string("mocapforge-stats")),
                   w->SetAttribute("/", "kind", st.kind), w->SetAttribute("/", "layout", st.layout_json),
                   w->SetAttribute("/", "config", st.config_toml), w->SetAttribute("/", "parts", st.parts),
                   w->SetAttribute("/", "val_groups", st.val_groups)}) {
    if (!s.ok()) return s;
  }
  if (st.kind == "partial") {
    if (st.candidate_x.size() != st.candidates.size() || st.candidate_y.size() != st.candidates.size()) {
      return Status::Error(ErrorKind::kInternal, path + ": one accumulator per candidate expected");
    }
    for (Status s : {WriteCandidates(w.get(), "/candidates/X", st.candidate_x, st.x.dims()),
                     WriteCandidates(w.get(), "/candidates/Y", st.candidate_y, st.y.dims()),
                     w->SetAttribute("/", "partition", std::span<const std::int32_t>(st.partition)),
                     w->SetAttribute("/", "groups", st.groups), w->SetAttribute("/", "candidates", st.candidates)}) {
      if (!s.ok()) return s;
    }
  }
  return w->Commit();
}

Status ReadStatsFile(const std::string& path, StatsFile* st) {
  *st = StatsFile();
  std::unique_ptr<formats::H5Reader> r;
  if (Status s = formats::H5Reader::Open(path, &r); !s.ok()) return s;
  std::string format;
  if (!r->GetAttribute("/", "format", &format).ok() || format != "mocapforge-stats") {
    return Status::Error(ErrorKind::kBadInput, path + ": not a mocapforge statistics file");
  }
  auto side = [&](const std::string& g, features::ColumnStats* cs, features::Normalisation* nm) -> Status {
    std::vector<double> count;
    std::vector<std::int32_t> zero;
    std::vector<std::uint64_t> d;
    for (Status s : {r->ReadFloat64(g + "/count", &count, &d), r->ReadFloat64(g + "/mean", &cs->mean, &d),
                     r->ReadFloat64(g + "/m2", &cs->m2, &d), r->ReadFloat32(g + "/std", &nm->std, &d),
                     r->ReadFloat32(g + "/mean_used", &nm->mean, &d), r->ReadInt32(g + "/zero_std_columns", &zero, &d)}) {
      if (!s.ok()) return s;
    }
    if (count.size() != 1 || cs->m2.size() != cs->mean.size() || nm->std.size() != cs->mean.size()) {
      return Status::Error(ErrorKind::kBadInput, path + ": " + g + " statistics have inconsistent sizes");
    }
    cs->count = static_cast<std::uint64_t>(count[0]);
    nm->zero_std_columns.assign(zero.begin(), zero.end());
    return Status::Ok();
  };
  if (Status s = side("/X", &st->x, &st->norm_x); !s.ok()) return s;
  if (Status s = side("/Y", &st->y, &st->norm_y); !s.ok()) return s;
  for (Status s : {r->GetAttribute("/", "kind", &st->kind), r->GetAttribute("/", "layout", &st->layout_json),
                   r->GetAttribute("/", "config", &st->config_toml), r->GetAttribute("/", "parts", &st->parts)}) {
    if (!s.ok()) return s;
  }
  (void)r->GetAttribute("/", "val_groups", &st->val_groups);  // absent in files of shards-1
  if (st->kind == "partial") {
    for (Status s : {r->GetAttribute("/", "partition", &st->partition), r->GetAttribute("/", "groups", &st->groups),
                     r->GetAttribute("/", "candidates", &st->candidates)}) {
      if (!s.ok()) {
        return Status::Error(ErrorKind::kBadInput, path + ": partial statistics without the partition, groups and "
                                                          "candidates of this version: rerun the partition's build");
      }
    }
    for (Status s : {ReadCandidates(*r, path, "/candidates/X", st->candidates.size(), st->x.dims(), &st->candidate_x),
                     ReadCandidates(*r, path, "/candidates/Y", st->candidates.size(), st->y.dims(), &st->candidate_y)}) {
      if (!s.ok()) return s;
    }
  }
  return Status::Ok();
}

// ---- leftovers of killed runs -----------------------------------------------------------------

namespace {

// The pid of a temporary file "<base>.tmp-<pid>" (formats::TemporaryPathFor), or -1.
long TemporaryFilePid(const std::string& name, std::string* base) {
  const std::size_t at = name.rfind(".tmp-");
  if (at == std::string::npos || at == 0) return -1;
  const std::string digits = name.substr(at + 5);
  if (digits.empty() || digits.size() > 9) return -1;
  for (char c : digits) {
    if (c < '0' || c > '9') return -1;
  }
  *base = name.substr(0, at);
  return std::stol(digits);
}

// Whether process `pid` may still be writing its temporary file: this process, or one that is
// alive on this machine (signal 0 reaches it, or it exists under another user).
bool MayStillBeWriting(long pid) {
  if (pid == static_cast<long>(::getpid())) return true;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

}  // namespace

int RemoveTemporaryFiles(const std::string& dir, const std::function<bool(const std::string&)>& ours) {
  std::vector<fs::path> leftovers;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    std::string base;
    const long pid = TemporaryFilePid(e.path().filename().string(), &base);
    if (pid > 0 && ours(base) && !MayStillBeWriting(pid)) leftovers.push_back(e.path());
  }
  int removed = 0;
  for (const fs::path& p : leftovers) removed += fs::remove(p, ec) ? 1 : 0;
  return removed;
}

}  // namespace mocapforge::pipeline
