#include "inspect/html_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <utility>

#include <nlohmann/json.hpp>

#include "formats/config.h"
#include "formats/file_io.h"
#include "formats/json_access.h"
#include "inspect/view.h"

namespace mocapforge::inspect {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr std::uintmax_t kMaxRenderBytes = 8u << 20;  // larger SVGs are not embedded

// The gait classes in their order (DESIGN.md section 3) and their colours on the page (those of
// inspect/render.cc, so embedded renders and the clip table agree).
constexpr const char* kGaits[] = {"stand", "walk", "jog", "jump", "crouch"};
constexpr const char* kGaitColours[] = {"#bdbdbd", "#8cc084", "#f5a65b", "#b48ecf", "#c9a27e"};

// v with `decimals` digits after the point.
std::string Fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// A number for people: 4 significant digits, "-" when not finite.
std::string Num(double v) {
  if (!std::isfinite(v)) return "&ndash;";
  if (v == 0.0) return "0";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string Int(long long v) {
  std::string digits = std::to_string(v < 0 ? -v : v);
  std::string out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += "&#8239;";  // narrow no-break space
    out += digits[i];
  }
  return (v < 0 ? "-" : "") + out;
}

std::string Bytes(double bytes) {
  const char* units[] = {"B", "kB", "MB", "GB", "TB"};
  int u = 0;
  while (bytes >= 1000.0 && u < 4) {
    bytes /= 1000.0;
    ++u;
  }
  return Fixed(bytes, u == 0 ? 0 : 1) + " " + units[u];
}

// A link to the viewer page written beside a render (<stem>.html, by `mocapforge view`), or ""
// when there is none (docs/view.md).
std::string ViewerLink(const std::string& svg_path) {
  const fs::path page = fs::path(svg_path).replace_extension(".html");
  std::error_code ec;
  if (!fs::is_regular_file(page, ec)) return "";
  return " <a class=\"viewer\" href=\"" + HtmlEscape(FileUrl(page.string())) + "\">play in 3D</a>";
}

std::string Base64(std::string_view data) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((data.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < data.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(data[i]) << 16) | (static_cast<unsigned char>(data[i + 1]) << 8) |
                       static_cast<unsigned char>(data[i + 2]);
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += table[(v >> 6) & 63];
    out += table[v & 63];
  }
  if (i < data.size()) {
    unsigned v = static_cast<unsigned char>(data[i]) << 16;
    if (i + 1 < data.size()) v |= static_cast<unsigned char>(data[i + 1]) << 8;
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += i + 1 < data.size() ? table[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

double NumberOr(const json* j, double fallback) {
  return j != nullptr && j->is_number() ? j->get<double>() : fallback;
}

std::string StringOr(const json* j, const std::string& fallback) {
  return j != nullptr && j->is_string() ? j->get<std::string>() : fallback;
}

// A JSON scalar as escaped text; lists and objects as a short summary.
std::string ScalarText(const json& v) {
  if (v.is_string()) return HtmlEscape(v.get<std::string>());
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number_integer()) return Int(v.get<long long>());
  if (v.is_number()) return Num(v.get<double>());
  if (v.is_array()) {
    if (v.size() <= 6) {
      std::string s;
      for (const json& e : v) s += (s.empty() ? "" : ", ") + ScalarText(e);
      return "[" + s + "]";
    }
    return Int(static_cast<long long>(v.size())) + " entries";
  }
  if (v.is_null()) return "&ndash;";
  return HtmlEscape(v.dump());
}

// ---- histograms ------------------------------------------------------------------------------

struct Histogram {
  std::vector<int> columns;  // the block's columns it counts: all but the zero-std ones (unless all are)
  ValueStats values;         // the statistics of those columns (range, mean and std lines)
  double lo = 0.0, hi = 1.0;
  std::vector<std::uint64_t> bins;
  std::uint64_t below = 0, above = 0, not_finite = 0;
};

// The range of a block's histogram: mean +- 4 std within [min, max] (so that a few outliers do
// not squeeze the bulk into one bin); a constant block gets [v - 0.5, v + 0.5].
void RangeOf(const ValueStats& v, Histogram* h) {
  if (v.count == 0) {
    h->lo = -0.5;
    h->hi = 0.5;
    return;
  }
  const double s = v.Std();
  h->lo = std::max(v.min, v.mean - 4.0 * s);
  h->hi = std::min(v.max, v.mean + 4.0 * s);
  if (!(h->hi - h->lo > 1e-12 * std::max(1.0, std::fabs(v.mean)))) {
    h->lo = v.mean - 0.5;
    h->hi = v.mean + 0.5;
  }
}

std::string HistogramSvg(const Histogram& h, const ValueStats& v) {
  const double width = 360, height = 150, left = 8, right = 352, top = 16, bottom = 118;
  std::uint64_t peak = 1;
  for (std::uint64_t b : h.bins) peak = std::max(peak, b);
  const double bin_w = (right - left) / static_cast<double>(h.bins.size());
  auto x_of = [&](double value) { return left + (value - h.lo) / (h.hi - h.lo) * (right - left); };
  std::string s = "<svg class=\"hist\" viewBox=\"0 0 " + Fixed(width, 0) + " " + Fixed(height, 0) +
                  "\" role=\"img\">";
  s += "<rect x=\"0\" y=\"0\" width=\"360\" height=\"150\" fill=\"#fbfcfd\"/>";
  for (std::size_t i = 0; i < h.bins.size(); ++i) {
    if (h.bins[i] == 0) continue;
    double bar = (bottom - top) * static_cast<double>(h.bins[i]) / static_cast<double>(peak);
    bar = std::max(bar, 1.0);
    s += "<rect x=\"" + Fixed(left + bin_w * static_cast<double>(i), 2) + "\" y=\"" + Fixed(bottom - bar, 2) +
         "\" width=\"" + Fixed(std::max(bin_w - 0.6, 0.6), 2) + "\" height=\"" + Fixed(bar, 2) +
         "\" fill=\"#4a78b5\"><title>" + Int(static_cast<long long>(h.bins[i])) + " values</title></rect>";
  }
  s += "<line x1=\"" + Fixed(left, 1) + "\" y1=\"" + Fixed(bottom, 1) + "\" x2=\"" + Fixed(right, 1) +
       "\" y2=\"" + Fixed(bottom, 1) + "\" stroke=\"#555\" stroke-width=\"1\"/>";
  if (v.count > 0) {
    const double m = v.mean, sd = v.Std();
    for (double at : {m - sd, m + sd}) {
      if (at >= h.lo && at <= h.hi && sd > 0) {
        s += "<line x1=\"" + Fixed(x_of(at), 2) + "\" y1=\"" + Fixed(top, 1) + "\" x2=\"" + Fixed(x_of(at), 2) +
             "\" y2=\"" + Fixed(bottom, 1) + "\" stroke=\"#d08a2b\" stroke-width=\"1\" stroke-dasharray=\"3 2\"/>";
      }
    }
    if (m >= h.lo && m <= h.hi) {
      s += "<line x1=\"" + Fixed(x_of(m), 2) + "\" y1=\"" + Fixed(top - 4, 1) + "\" x2=\"" + Fixed(x_of(m), 2) +
           "\" y2=\"" + Fixed(bottom, 1) + "\" stroke=\"#c0392b\" stroke-width=\"1.5\"/>";
    }
  }
  const std::string label = "font-size=\"11\" fill=\"#333\" font-family=\"sans-serif\"";
  s += "<text x=\"" + Fixed(left, 1) + "\" y=\"134\" " + label + ">" + Num(h.lo) + "</text>";
  s += "<text x=\"" + Fixed(right, 1) + "\" y=\"134\" text-anchor=\"end\" " + label + ">" + Num(h.hi) + "</text>";
  if (h.lo < 0.0 && h.hi > 0.0 && x_of(0.0) > left + 40 && x_of(0.0) < right - 40) {
    s += "<line x1=\"" + Fixed(x_of(0.0), 2) + "\" y1=\"" + Fixed(bottom, 1) + "\" x2=\"" + Fixed(x_of(0.0), 2) +
         "\" y2=\"" + Fixed(bottom + 4, 1) + "\" stroke=\"#555\"/>";
    s += "<text x=\"" + Fixed(x_of(0.0), 2) + "\" y=\"134\" text-anchor=\"middle\" " + label + ">0</text>";
  }
  s += "<text x=\"" + Fixed(left, 1) + "\" y=\"11\" " + label + ">peak " + Int(static_cast<long long>(peak)) +
       "</text>";
  if (h.below + h.above > 0) {
    s += "<text x=\"" + Fixed(right, 1) + "\" y=\"11\" text-anchor=\"end\" " + label + ">" +
         Int(static_cast<long long>(h.below)) + " below, " + Int(static_cast<long long>(h.above)) +
         " above the range</text>";
  }
  s += "<text x=\"180\" y=\"147\" text-anchor=\"middle\" font-size=\"10\" fill=\"#777\" font-family=\"sans-serif\">"
       "normalised value (red: mean, dashed: mean &#177; std)</text>";
  s += "</svg>";
  return s;
}

// A stacked bar of the gait shares.
std::string GaitBar(const json* shares) {
  const double width = 120, height = 12;
  std::string s = "<svg class=\"gait\" viewBox=\"0 0 120 12\" width=\"120\" height=\"12\" role=\"img\">";
  double x = 0.0;
  std::string title;
  for (int g = 0; g < 5; ++g) {
    const double share = NumberOr(formats::Field(*shares, kGaits[g]), 0.0);
    if (share <= 0.0) continue;
    const double w = std::min(width - x, share * width);
    s += "<rect x=\"" + Fixed(x, 2) + "\" y=\"0\" width=\"" + Fixed(w, 2) + "\" height=\"" + Fixed(height, 0) +
         "\" fill=\"" + kGaitColours[g] + "\"><title>" + kGaits[g] + " " + Fixed(share * 100.0, 0) +
         "%</title></rect>";
    x += w;
  }
  s += "<rect x=\"0.5\" y=\"0.5\" width=\"119\" height=\"11\" fill=\"none\" stroke=\"#999\"/></svg>";
  return s;
}

// Text of the gait shares: "56% stand, 27% jump, 17% walk" (largest first, zeros left out).
std::string GaitText(const json* shares) {
  std::vector<std::pair<double, int>> order;
  for (int g = 0; g < 5; ++g) order.push_back({NumberOr(formats::Field(*shares, kGaits[g]), 0.0), g});
  std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::string s;
  for (const auto& [share, g] : order) {
    if (share < 0.005) continue;
    s += (s.empty() ? "" : ", ") + Fixed(share * 100.0, 0) + "%&nbsp;" + kGaits[g];
  }
  return s.empty() ? "&ndash;" : s;
}

// The terrain stage's figures of one clip (pipeline/terrain_stage.cc), in words and millimetres;
// other numeric fields as key and value.
std::string TerrainText(const json& terrain) {
  std::vector<std::string> lines;
  const json* variants = formats::Field(terrain, "variants");
  const json* segments = formats::Field(terrain, "segments");
  const json* flat = formats::Field(terrain, "flat_segments");
  if (variants != nullptr && variants->is_number()) {
    std::string line = ScalarText(*variants) + " variant" + (variants->get<double>() == 1.0 ? "" : "s");
    if (segments != nullptr && segments->is_number()) {
      line += ", " + ScalarText(*segments) + " segment" + (segments->get<double>() == 1.0 ? "" : "s");
      if (flat != nullptr && flat->is_number()) line += " (" + ScalarText(*flat) + " flat)";
    }
    lines.push_back(line);
  }
  auto mm = [](const json* v) { return Fixed(v->get<double>() * 1000.0, 1); };
  const json* before = formats::Field(terrain, "contact_residual_before_max_m");
  const json* after = formats::Field(terrain, "contact_residual_max_m");
  if (after != nullptr && after->is_number()) {
    std::string line = "contact residual max ";
    if (before != nullptr && before->is_number()) line += mm(before) + " &rarr; ";
    lines.push_back(line + mm(after) + " mm");
  }
  if (const json* p = formats::Field(terrain, "penetration_max_m"); p != nullptr && p->is_number()) {
    lines.push_back("penetration max " + mm(p) + " mm");
  }
  static const std::set<std::string> kShown = {"variants", "segments", "flat_segments", "contact_residual_before_max_m",
                                               "contact_residual_max_m", "penetration_max_m", "up_to_date", "rays",
                                               "ray_retries"};
  for (const auto& [key, value] : terrain.items()) {
    if (kShown.count(key) == 0 && value.is_number()) lines.push_back(HtmlEscape(key) + " " + ScalarText(value));
  }
  std::string s;
  for (const std::string& line : lines) s += (s.empty() ? "" : "<br>") + line;
  return s.empty() ? "&ndash;" : s;
}

const char* kCss = R"(
body{font-family:-apple-system,"Segoe UI",Roboto,"DejaVu Sans",Arial,sans-serif;font-size:14px;color:#1d232a;
 margin:0;background:#f3f5f7;line-height:1.4}
main{max-width:1160px;margin:0 auto;padding:16px 20px 40px;background:#fff}
h1{font-size:24px;margin:8px 0 2px}h2{font-size:18px;margin:28px 0 8px;border-bottom:2px solid #dde3ea;padding-bottom:3px}
h3{font-size:14px;margin:0 0 4px}
.sub{color:#5a6572;margin:0 0 12px;word-break:break-all}
table{border-collapse:collapse;margin:4px 0 8px;font-size:12.5px}
th,td{padding:3px 7px;border-bottom:1px solid #e4e8ee;text-align:left;vertical-align:top}
th{background:#eef2f6;font-weight:600;white-space:nowrap}
td.n,th.n{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
tr:nth-child(even) td{background:#fafbfc}
table.kv td:first-child{color:#5a6572;white-space:nowrap}
.cards{display:grid;grid-template-columns:repeat(3,minmax(0,1fr));gap:12px}
.card{border:1px solid #dde3ea;border-radius:6px;padding:8px;background:#fff}
.hist{width:100%;height:auto;display:block}
.card p{margin:4px 0 0;font-size:12px;color:#3c4650}
.side{display:inline-block;font-size:11px;font-weight:700;color:#fff;background:#5b7896;border-radius:3px;padding:0 5px;margin-right:4px}
.skipped td{background:#fdeeee !important}
.status-ok{color:#1e7b34;font-weight:600}.status-skipped{color:#b42318;font-weight:600}
.desc{color:#5a6572;max-width:420px}
.legend span{display:inline-block;margin-right:12px;font-size:12px}
.legend i{display:inline-block;width:10px;height:10px;margin-right:4px;vertical-align:-1px}
.small{font-size:12px;color:#5a6572}
figure{margin:0 0 16px;border:1px solid #dde3ea;border-radius:6px;padding:8px}
figure img{max-width:100%;height:auto;display:block}
figcaption{font-size:12px;color:#3c4650;margin-top:4px}
.warn{background:#fff7e6;border:1px solid #f0c36d;padding:6px 10px;border-radius:4px}
code{font-size:12px;background:#f1f3f5;padding:0 3px;border-radius:3px}
)";

struct ClipRow {
  std::string id;
  const json* report = nullptr;  // its report.json entry
  const json* table = nullptr;   // its clips-table entry
};

}  // namespace

std::string HtmlEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

namespace {

// Second pass: the histograms of every block, over the range of its first-pass statistics.
Status ComputeHistograms(const DatasetInfo& info, const DatasetStats& stats, const HtmlReportOptions& options,
                         std::vector<std::vector<Histogram>>* out) {
  std::vector<std::vector<Histogram>>& hists = *out;
  hists.assign(stats.sides.size(), {});
  for (std::size_t k = 0; k < stats.sides.size(); ++k) {
    const SideStats& side = stats.sides[k];
    for (const BlockStats& b : side.blocks) {
      Histogram h;
      // Constant columns would pile up in one bin and hide the shape of the rest; they are listed
      // as zero-std columns anyway.
      const std::set<int> zero(b.zero_std_columns.begin(), b.zero_std_columns.end());
      for (int c = b.block.start; c < b.block.stop; ++c) {
        if (zero.count(c) == 0 || static_cast<int>(zero.size()) == b.block.size()) {
          h.columns.push_back(c);
          h.values.Merge(side.columns[static_cast<std::size_t>(c)]);
        }
      }
      RangeOf(h.values, &h);
      h.bins.assign(static_cast<std::size_t>(options.bins), 0);
      hists[k].push_back(std::move(h));
    }
  }
  RowReadOptions read;
  read.split = options.split;
  const Status pass = ForEachRowBlock(info, read, [&](const RowBlock& rb) {
    const std::size_t k = static_cast<std::size_t>(rb.side);
    const SideStats& side = stats.sides[k];
    const std::size_t d = static_cast<std::size_t>(rb.columns);
    for (std::size_t bi = 0; bi < side.blocks.size(); ++bi) {
      Histogram& h = hists[k][bi];
      const double scale = static_cast<double>(h.bins.size()) / (h.hi - h.lo);
      for (std::uint64_t r = 0; r < rb.rows; ++r) {
        const double* row = rb.values.data() + r * d;
        for (int c : h.columns) {
          const double v = row[c];
          if (!std::isfinite(v)) {
            ++h.not_finite;
          } else if (v < h.lo) {
            ++h.below;
          } else if (v > h.hi) {
            ++h.above;
          } else {
            const auto bin = static_cast<std::size_t>((v - h.lo) * scale);
            ++h.bins[std::min(bin, h.bins.size() - 1)];
          }
        }
      }
    }
    return Status::Ok();
  });
  return pass;
}

// report.json: the given one, the dataset's, else the work directory's (from the config). A
// missing one is a warning, unless it was given.
Status FindReportJson(const DatasetInfo& info, const HtmlReportOptions& options, json* out, HtmlReportResult* result) {
  json& report = *out;
  std::vector<std::string> candidates;
  if (!options.report_json.empty()) {
    candidates.push_back(options.report_json);
  } else {
    candidates.push_back(info.dir + "/report.json");
    formats::Config config;
    if (!info.config_toml.empty() && formats::LoadConfig(info.config_toml, "config attribute", &config).ok()) {
      candidates.push_back(config.output.work + "/report.json");
    }
  }
  for (const std::string& path : candidates) {
    std::string text;
    std::error_code ec;
    if (!fs::is_regular_file(path, ec) || !formats::ReadFileInto(path, &text).ok()) continue;
    report = json::parse(text, nullptr, false);
    if (report.is_discarded() || !report.is_object()) {
      result->warnings.push_back(path + ": is not a JSON object; the clip table is left out");
      report = json();
      continue;
    }
    result->report_json = path;
    break;
  }
  if (result->report_json.empty()) {
    if (!options.report_json.empty()) {
      return Status::Error(ErrorKind::kBadInput, options.report_json + ": cannot be read as a report.json");
    }
    result->warnings.push_back("no report.json found (looked for " + candidates.front() +
                               (candidates.size() > 1 ? " and " + candidates.back() : std::string()) +
                               "); the clip table is left out");
  }
  return Status::Ok();
}

// The clip rows: report.json's clips in its order, then clips of the table it does not have;
// with the clip counts of the table's splits and the skipped clips of the report. The rows point
// into `report` and `clips_table`.
struct ClipTable {
  std::vector<ClipRow> clips;
  int train_clips = 0, val_clips = 0, skipped = 0;
};
void CollectClips(const json& report, const json& clips_table, ClipTable* table) {
  std::vector<ClipRow>& clips = table->clips;
  int& train_clips = table->train_clips;
  int& val_clips = table->val_clips;
  int& skipped = table->skipped;
  std::map<std::string, std::size_t> index;
  if (const json* list = formats::Field(report, "clips"); list != nullptr && list->is_array()) {
    for (const json& c : *list) {
      const std::string id = StringOr(formats::Field(c, "id"), "");
      if (id.empty() || index.count(id)) continue;
      index[id] = clips.size();
      clips.push_back({id, &c, nullptr});
    }
  }
  if (clips_table.is_array()) {
    for (const json& c : clips_table) {
      const std::string id = StringOr(formats::Field(c, "name"), "");
      const std::string split = StringOr(formats::Field(c, "split"), "");
      if (split == "train") ++train_clips;
      if (split == "val") ++val_clips;
      if (id.empty()) continue;
      if (auto it = index.find(id); it != index.end()) {
        clips[it->second].table = &c;
      } else {
        index[id] = clips.size();
        clips.push_back({id, nullptr, &c});
      }
    }
  }
  for (const ClipRow& c : clips) {
    if (c.report != nullptr && StringOr(formats::Field(*c.report, "status"), "ok") != "ok") ++skipped;
  }
}

struct Render {
  std::string path, caption;
};

// Renders: <clip id>.svg first (clip order), then the other SVGs, by name; at most max_renders.
Status FindRenders(const HtmlReportOptions& options, const std::vector<ClipRow>& clips, std::vector<Render>* out,
                   HtmlReportResult* result) {
  std::vector<Render>& renders = *out;
  if (!options.renders_dir.empty()) {
    std::error_code ec;
    if (!fs::is_directory(options.renders_dir, ec)) {
      return Status::Error(ErrorKind::kBadInput, options.renders_dir + ": --renders is not a directory");
    }
    std::set<std::string> files;
    for (const fs::directory_entry& e : fs::directory_iterator(options.renders_dir, ec)) {
      if (e.is_regular_file() && e.path().extension() == ".svg") files.insert(e.path().string());
    }
    std::vector<Render> matched, others;
    std::set<std::string> used;
    for (const ClipRow& c : clips) {
      const std::string path = (fs::path(options.renders_dir) / (c.id + ".svg")).string();
      if (files.count(path)) {
        matched.push_back({path, "clip " + c.id});
        used.insert(path);
      }
    }
    for (const std::string& f : files) {
      if (!used.count(f)) others.push_back({f, fs::path(f).filename().string()});
    }
    renders = matched;
    renders.insert(renders.end(), others.begin(), others.end());
    if (static_cast<int>(renders.size()) > options.max_renders) {
      result->warnings.push_back(std::to_string(renders.size() - static_cast<std::size_t>(std::max(0, options.max_renders))) +
                                 " of " + std::to_string(renders.size()) + " SVGs in " + options.renders_dir +
                                 " not embedded (--max-renders " + std::to_string(options.max_renders) + ")");
      renders.resize(static_cast<std::size_t>(std::max(0, options.max_renders)));
    }
  }
  return Status::Ok();
}

// The page's head, title and warnings.
void PageHead(const DatasetInfo& info, const HtmlReportResult& result, std::string* out) {
  std::string& h = *out;
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  h += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  h += "<title>mocapforge report: " + HtmlEscape(info.dir) + "</title>\n<style>" + kCss + "</style>\n</head>\n<body>\n<main>\n";
  h += "<h1>mocapforge dataset report</h1>\n<p class=\"sub\">" + HtmlEscape(info.dir) + " &middot; layout <b>" +
       HtmlEscape(info.layout.name) + "</b> &middot; written by mocapforge " + HtmlEscape(info.version) + "</p>\n";
  for (const std::string& w : result.warnings) h += "<p class=\"warn\">" + HtmlEscape(w) + "</p>\n";
}

void SummarySection(const DatasetInfo& info, const DatasetStats& stats, const ClipTable& table,
                    const HtmlReportOptions& options, const HtmlReportResult& result, std::string* out) {
  std::string& h = *out;
  const int train_clips = table.train_clips, val_clips = table.val_clips, skipped = table.skipped;
  h += "<h2 id=\"summary\">Summary</h2>\n<table class=\"kv\">\n";
  auto kv = [&h](const std::string& key, const std::string& value_html) {
    h += "<tr><td>" + HtmlEscape(key) + "</td><td>" + value_html + "</td></tr>\n";
  };
  kv("clips", Int(train_clips + val_clips) + " in the dataset (" + Int(train_clips) + " train, " + Int(val_clips) +
                  " val)" + (skipped > 0 ? ", <b>" + Int(skipped) + " skipped</b>" : std::string(", none skipped")));
  kv("rows", Int(info.train_rows) + " train, " + Int(info.val_rows) + " val");
  int train_shards = 0, val_shards = 0;
  for (const DatasetShard& s : info.shards) (s.split == "train" ? train_shards : val_shards) += 1;
  kv("shards", Int(static_cast<long long>(info.shards.size())) + " (" + Int(train_shards) + " train, " +
                   Int(val_shards) + " val), " + Bytes(static_cast<double>(info.bytes)) + " (" + Int(info.bytes) +
                   " bytes)");
  kv("layout", HtmlEscape(info.layout.name) + ": X " + Int(info.layout.x_dim()) + " columns in " +
                   Int(static_cast<long long>(info.layout.x.size())) + " blocks, Y " + Int(info.layout.y_dim()) +
                   " columns in " + Int(static_cast<long long>(info.layout.y.size())) + " blocks" +
                   (info.layout.has_phase ? ", P (phase)" : ""));
  kv("statistics below", std::string("the ") + SplitSelectionName(options.split) + " split, " + Int(stats.rows) +
                             " rows, normalised values as stored in the shards");
  if (!result.report_json.empty()) kv("clip report", "<code>" + HtmlEscape(result.report_json) + "</code>");
  for (const std::string& m : info.manifests) kv("manifest", "<code>" + HtmlEscape(m) + "</code>");
  h += "</table>\n";
}

// pipeline::Stage summaries from report.json.
void StagesSection(const json& report, std::string* out) {
  std::string& h = *out;
  if (const json* stages = formats::Field(report, "stages"); stages != nullptr && stages->is_object() && !stages->empty()) {
    h += "<h2 id=\"stages\">Stages</h2>\n<table>\n<tr><th>stage</th><th>summary</th></tr>\n";
    for (const auto& [name, summary] : stages->items()) {
      std::string text;
      if (summary.is_object()) {
        for (const auto& [key, value] : summary.items()) {
          text += (text.empty() ? "" : " &middot; ") + HtmlEscape(key) + " <b>" + ScalarText(value) + "</b>";
        }
      } else {
        text = ScalarText(summary);
      }
      h += "<tr><td>" + HtmlEscape(name) + "</td><td>" + text + "</td></tr>\n";
    }
    h += "</table>\n";
  }
}

// Layout with statistics.
void BlocksSection(const DatasetStats& stats, const HtmlReportOptions& options, std::string* out) {
  std::string& h = *out;
  h += "<h2 id=\"layout\">Blocks</h2>\n<p class=\"small\">Statistics of the normalised values of the " +
       std::string(SplitSelectionName(options.split)) +
       " split (<code>(x - mean) / std</code> with <code>/norm</code>); std is the pooled std of all the block's "
       "values; zero-std columns have a std below 1e-6.</p>\n";
  h += "<table>\n<tr><th>side</th><th>block</th><th class=\"n\">columns</th><th>shape</th><th>norm</th>"
       "<th class=\"n\">mean</th><th class=\"n\">std</th><th class=\"n\">min</th><th class=\"n\">max</th>"
       "<th class=\"n\">NaN/Inf</th><th class=\"n\">zero-std</th><th>description</th></tr>\n";
  for (const SideStats& side : stats.sides) {
    for (const BlockStats& b : side.blocks) {
      std::string shape;
      for (std::size_t a = 0; a < b.block.shape.size(); ++a) {
        if (a > 0) shape += "&times;";
        shape += std::to_string(b.block.shape[a]);
      }
      h += "<tr><td><span class=\"side\">" + std::string(side.side == Side::kX ? "X" : side.side == Side::kY ? "Y" : "P") +
           "</span></td><td><a href=\"#hist-" + SideName(side.side) + "-" + HtmlEscape(b.block.name) + "\">" +
           HtmlEscape(b.block.name) + "</a></td><td class=\"n\">" + Int(b.block.start) + "&ndash;" + Int(b.block.stop) +
           "</td><td>" + shape + "</td><td>" + (b.block.norm == features::NormClass::kJoint ? "joint" : "other") +
           "</td><td class=\"n\">" + Num(b.values.mean) + "</td><td class=\"n\">" + Num(b.values.Std()) +
           "</td><td class=\"n\">" + Num(b.values.min) + "</td><td class=\"n\">" + Num(b.values.max) +
           "</td><td class=\"n\">" + Int(static_cast<long long>(b.values.nan + b.values.inf)) + "</td><td class=\"n\">" +
           Int(static_cast<long long>(b.zero_std_columns.size())) + "</td><td class=\"desc\">" +
           HtmlEscape(b.block.description) + "</td></tr>\n";
    }
  }
  h += "</table>\n";
}

void HistogramsSection(const DatasetStats& stats, const std::vector<std::vector<Histogram>>& hists,
                       const HtmlReportOptions& options, std::string* out, HtmlReportResult* result) {
  std::string& h = *out;
  h += "<h2 id=\"histograms\">Histograms</h2>\n<p class=\"small\">" + std::to_string(options.bins) +
       " bins of the values of the block's columns, pooled (its zero-std columns left out: they are constant), "
       "over mean &#177; 4 std within [min, max]; bar heights are linear in the count.</p>\n";
  for (std::size_t k = 0; k < stats.sides.size(); ++k) {
    const SideStats& side = stats.sides[k];
    h += "<h3>" + std::string(side.side == Side::kX ? "X (inputs)" : side.side == Side::kY ? "Y (outputs)" : "P (phase)") +
         "</h3>\n<div class=\"cards\">\n";
    for (std::size_t bi = 0; bi < side.blocks.size(); ++bi) {
      const BlockStats& b = side.blocks[bi];
      const Histogram& hist = hists[k][bi];
      h += "<div class=\"card\" id=\"hist-" + std::string(SideName(side.side)) + "-" + HtmlEscape(b.block.name) +
           "\"><h3><span class=\"side\">" + (side.side == Side::kX ? "X" : side.side == Side::kY ? "Y" : "P") +
           "</span>" + HtmlEscape(b.block.name) + " <span class=\"small\">(" + Int(b.block.size()) +
           " columns)</span></h3>\n" + HistogramSvg(hist, hist.values) + "\n<p>mean " + Num(b.values.mean) + ", std " +
           Num(b.values.Std()) + ", min " + Num(b.values.min) + ", max " + Num(b.values.max);
      if (!b.zero_std_columns.empty()) {
        h += "; " + Int(static_cast<long long>(b.zero_std_columns.size())) + " zero-std column" +
             (b.zero_std_columns.size() == 1 ? "" : "s");
        if (static_cast<int>(hist.columns.size()) < b.block.size()) h += " (not in the histogram)";
      }
      if (hist.not_finite > 0) h += "; <b>" + Int(static_cast<long long>(hist.not_finite)) + " NaN/Inf</b>";
      h += "</p></div>\n";
      ++result->blocks;
    }
    h += "</div>\n";
  }
}

// One row of the clip table.
std::string ClipRowHtml(const ClipRow& c, int n) {
  static const json kEmpty = json::object();
  const json& r = c.report != nullptr ? *c.report : kEmpty;
  const json& t = c.table != nullptr ? *c.table : kEmpty;
  const std::string status = c.report != nullptr ? StringOr(formats::Field(r, "status"), "ok") : "not in report.json";
  const json* ingest = formats::Field(r, "ingest");
  const json* labels = formats::Field(r, "labels");
  const json* features_fields = formats::Field(r, "features");
  const json* terrain = formats::Field(r, "terrain");
  const json* split_field = formats::Field(t, "split");
  const std::string split = split_field != nullptr && split_field->is_string()
                                ? HtmlEscape(split_field->get<std::string>())
                                : std::string(status == "ok" ? "?" : "&ndash;");
  std::string frames = "&ndash;";
  if (ingest != nullptr && formats::Field(*ingest, "frames") != nullptr) {
    frames = ScalarText(*formats::Field(*ingest, "frames"));
    if (const json* fps = formats::Field(*ingest, "fps"); fps != nullptr && fps->is_number()) {
      frames += " <span class=\"small\">@" + Num(fps->get<double>()) + "</span>";
    }
  } else if (const json* f = formats::Field(t, "frames"); f != nullptr) {
    frames = ScalarText(*f);
  }
  std::string rows = "&ndash;";
  if (features_fields != nullptr && formats::Field(*features_fields, "rows") != nullptr) {
    rows = ScalarText(*formats::Field(*features_fields, "rows"));
  }
  std::string duty[4] = {"&ndash;", "&ndash;", "&ndash;", "&ndash;"};
  const char* feet[4] = {"left_heel", "left_toe", "right_heel", "right_toe"};
  std::string gait = "&ndash;";
  if (labels != nullptr) {
    if (const json* d = formats::Field(*labels, "duty_factor"); d != nullptr) {
      for (int f = 0; f < 4; ++f) {
        if (const json* v = formats::Field(*d, feet[f]); v != nullptr && v->is_number()) duty[f] = Fixed(v->get<double>(), 2);
      }
    }
    if (const json* g = formats::Field(*labels, "gait_share"); g != nullptr && g->is_object()) {
      gait = GaitBar(g) + "<br><span class=\"small\">" + GaitText(g);
      if (const json* src = formats::Field(*labels, "gait_source"); src != nullptr) gait += " (" + ScalarText(*src) + ")";
      gait += "</span>";
    }
  }
  std::string terrain_text = "&ndash;";
  if (terrain != nullptr && terrain->is_object()) {
    terrain_text = TerrainText(*terrain);
  } else if (status == "ok") {
    terrain_text = "flat";
  }
  std::string notes;
  if (const json* reason = formats::Field(r, "reason"); reason != nullptr && reason->is_string()) {
    notes += HtmlEscape(reason->get<std::string>());
  }
  auto add_warnings = [&notes](const json* w) {
    if (w == nullptr || !w->is_array()) return;
    for (const json& e : *w) notes += (notes.empty() ? "" : "<br>") + ScalarText(e);
  };
  add_warnings(formats::Field(r, "warnings"));
  for (const json* stage : {ingest, labels, features_fields, terrain}) {
    if (stage != nullptr) add_warnings(formats::Field(*stage, "warnings"));
  }
  if (const json* m = formats::Field(t, "mirrored"); m != nullptr && m->is_boolean() && m->get<bool>()) {
    notes += std::string(notes.empty() ? "" : "<br>") + "mirror image";
  }
  std::string h = std::string("<tr") + (status == "ok" ? "" : " class=\"skipped\"") + "><td class=\"n\">" + Int(n) +
       "</td><td>" + HtmlEscape(c.id) + "</td><td>" + split + "</td><td class=\"" +
       (status == "ok" ? "status-ok" : "status-skipped") + "\">" + HtmlEscape(status) + "</td><td class=\"n\">" +
       frames + "</td><td class=\"n\">" + rows + "</td>";
  for (const std::string& d : duty) h += "<td class=\"n\">" + d + "</td>";
  h += "<td>" + gait + "</td><td>" + terrain_text + "</td><td>" + notes + "</td></tr>\n";
  return h;
}

void ClipsSection(const std::vector<ClipRow>& clips, std::string* out, HtmlReportResult* result) {
  std::string& h = *out;
  h += "<h2 id=\"clips\">Clips</h2>\n";
  if (clips.empty()) {
    h += "<p class=\"small\">No clip information (no report.json and no clips table).</p>\n";
  } else {
    h += "<p class=\"legend\">gait shares: ";
    for (int g = 0; g < 5; ++g) {
      h += "<span><i style=\"background:" + std::string(kGaitColours[g]) + "\"></i>" + kGaits[g] + "</span>";
    }
    h += "&nbsp; duty factors: share of frames in contact, per foot (L/R heel, toe)</p>\n";
    h += "<table>\n<tr><th class=\"n\">#</th><th>clip</th><th>split</th><th>status</th><th class=\"n\">frames</th>"
         "<th class=\"n\">rows</th><th class=\"n\">L heel</th><th class=\"n\">L toe</th><th class=\"n\">R heel</th>"
         "<th class=\"n\">R toe</th><th>gait</th><th>terrain fit</th><th>notes</th></tr>\n";
    int n = 0;
    for (const ClipRow& c : clips) {
      h += ClipRowHtml(c, ++n);
      ++result->clips;
    }
    h += "</table>\n";
  }
}

// Renders, embedded as data: URIs.
void RendersSection(const std::vector<Render>& renders, std::string* out, HtmlReportResult* result) {
  std::string& h = *out;
  if (!renders.empty()) {
    h += "<h2 id=\"renders\">Renders</h2>\n";
    for (const Render& r : renders) {
      std::string svg;
      std::error_code ec;
      const std::uintmax_t size = fs::file_size(r.path, ec);
      if (ec || size > kMaxRenderBytes || !formats::ReadFileInto(r.path, &svg).ok()) {
        result->warnings.push_back(r.path + ": not embedded (unreadable or larger than 8 MB)");
        h += "<p class=\"warn\">" + HtmlEscape(r.path) + ": not embedded (unreadable or larger than 8 MB)</p>\n";
        continue;
      }
      h += "<figure><img alt=\"" + HtmlEscape(r.caption) + "\" src=\"data:image/svg+xml;base64," + Base64(svg) +
           "\"><figcaption>" + HtmlEscape(r.caption) + ViewerLink(r.path) + " <span class=\"small\">(" + HtmlEscape(r.path) +
           ")</span></figcaption></figure>\n";
      ++result->renders;
    }
  }
}

}  // namespace

Status MakeHtmlReport(const std::string& dir, const HtmlReportOptions& options, HtmlReportResult* result) {
  *result = HtmlReportResult{};
  if (options.bins < 1) return Status::Error(ErrorKind::kConfig, "report: bins must be >= 1");
  DatasetInfo info;
  if (Status s = OpenDataset(dir, &info); !s.ok()) return s;
  DatasetStatsOptions stats_options;
  stats_options.split = options.split;
  DatasetStats stats;
  if (Status s = ComputeDatasetStats(info, stats_options, &stats); !s.ok()) return s;
  std::vector<std::vector<Histogram>> hists;
  if (Status s = ComputeHistograms(info, stats, options, &hists); !s.ok()) return s;
  json report;
  if (Status s = FindReportJson(info, options, &report, result); !s.ok()) return s;
  const json clips_table = json::parse(info.clips_json, nullptr, false);
  ClipTable table;  // points into report and clips_table
  CollectClips(report, clips_table, &table);
  std::vector<Render> renders;
  if (Status s = FindRenders(options, table.clips, &renders, result); !s.ok()) return s;

  std::string h;
  h.reserve(1 << 20);
  PageHead(info, *result, &h);
  SummarySection(info, stats, table, options, *result, &h);
  StagesSection(report, &h);
  BlocksSection(stats, options, &h);
  HistogramsSection(stats, hists, options, &h, result);
  ClipsSection(table.clips, &h, result);
  RendersSection(renders, &h, result);
  h += "</main>\n</body>\n</html>\n";
  result->html = std::move(h);
  return Status::Ok();
}

Status WriteHtmlReport(const std::string& dir, const std::string& path, const HtmlReportOptions& options,
                       HtmlReportResult* result) {
  if (Status s = MakeHtmlReport(dir, options, result); !s.ok()) return s;
  if (Status s = formats::WriteFileAtomic(path, result->html); !s.ok()) {
    return Status::Error(ErrorKind::kIo, path + ": cannot write the report: " + s.message());
  }
  return Status::Ok();
}

}  // namespace mocapforge::inspect
