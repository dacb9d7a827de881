// The viewer page of one clip (docs/view.md): the work directory's clip read through
// LoadRenderClip and the pipeline readers, quantised, and written as one HTML page with the
// script of inspect/view_page_js.cc.
#include "inspect/view.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "features/gait.h"
#include "features/rows.h"
#include "formats/h5_file.h"
#include "inspect/html_report.h"
#include "inspect/view_page.h"
#include "pipeline/clip_files.h"

namespace mocapforge::inspect {

// ---------------------------------------------------------------------------------------------
// Encoders

std::string EncodeBase64(std::span<const std::uint8_t> bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const std::uint32_t word = (std::uint32_t{bytes[i]} << 16) | (std::uint32_t{bytes[i + 1]} << 8) | bytes[i + 2];
    for (int shift = 18; shift >= 0; shift -= 6) out += kAlphabet[(word >> shift) & 63u];
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    std::uint32_t word = std::uint32_t{bytes[i]} << 16;
    if (rest == 2) word |= std::uint32_t{bytes[i + 1]} << 8;
    out += kAlphabet[(word >> 18) & 63u];
    out += kAlphabet[(word >> 12) & 63u];
    out += rest == 2 ? kAlphabet[(word >> 6) & 63u] : '=';
    out += '=';
  }
  return out;
}

std::vector<std::uint8_t> QuantiseInt16(std::span<const float> values, float lo, float hi) {
  const double low = lo, span = hi > lo ? static_cast<double>(hi) - low : 1.0;
  std::vector<std::uint8_t> out;
  out.reserve(values.size() * 2);
  for (float v : values) {
    long q = 0;
    if (std::isfinite(v)) {
      const double t = std::clamp((static_cast<double>(v) - low) / span, 0.0, 1.0);
      q = std::lround(t * 65534.0) - 32767;
    }
    const auto u = static_cast<std::uint16_t>(static_cast<std::int16_t>(q));
    out.push_back(static_cast<std::uint8_t>(u & 0xFFu));
    out.push_back(static_cast<std::uint8_t>(u >> 8));
  }
  return out;
}

std::string FileUrl(const std::string& path) {
  std::error_code ec;
  std::filesystem::path absolute = std::filesystem::absolute(path, ec);
  const std::string text = (ec ? std::filesystem::path(path) : absolute).lexically_normal().string();
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out = "file://";
  for (unsigned char c : text) {
    const bool keep = std::isalnum(c) || c == '/' || c == '-' || c == '_' || c == '.' || c == '~';
    if (keep) {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 15u];
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Loading

Status ViewClip::Check() const {
  if (Status s = render.Check(); !s.ok()) return s;
  std::string problems;
  const auto need = [&](bool ok, const char* what) {
    if (!ok) problems += std::string(problems.empty() ? "" : "; ") + what;
  };
  const std::size_t f = static_cast<std::size_t>(render.frames), j = static_cast<std::size_t>(joints());
  need(j >= 1, "at least one joint");
  need(parents.size() == j && side.size() == j, "parents and side have one entry per joint");
  for (std::size_t k = 0; k < parents.size(); ++k) {
    need(parents[k] >= -1 && parents[k] < static_cast<int>(k), "parents before children");
  }
  for (int c : contact_joints) need(c >= 0 && c < joints(), "contact joints among the joints");
  need(positions.size() == f * j, "positions has frames * joints entries");
  need(phase.size() == f, "phase has one value per frame");
  need(auto_gait.empty() || auto_gait.size() == f * static_cast<std::size_t>(features::kGaitClasses),
       "auto_gait empty or 5 values per frame");
  need(trajectory_step >= 1, "trajectory_step >= 1");
  if (problems.empty()) return Status::Ok();
  return Status::Error(ErrorKind::kInternal, "view input '" + render.id + "': expected " + problems);
}

Status ViewOptions::Check() const {
  std::string problems;
  if (max_map_cells < 2 || max_map_cells > 1024) problems += "view max_map_cells in [2, 1024]";
  if (!(map_margin_m >= 0.0)) problems += std::string(problems.empty() ? "" : "; ") + "view map_margin_m >= 0";
  if (problems.empty()) return Status::Ok();
  return Status::Error(ErrorKind::kInternal, "view options: expected " + problems);
}

namespace {

// The skeleton part of a view: the feature joints with their parents and sides, and the pose.
void TakePose(const pipeline::CanonicalClip& clip, ViewClip* v) {
  const std::vector<int> joints = features::FeatureJoints(clip.skeleton, clip.profile);
  const int all = clip.skeleton.joint_count();
  std::vector<int> index_of(static_cast<std::size_t>(all), -1);
  for (std::size_t k = 0; k < joints.size(); ++k) index_of[static_cast<std::size_t>(joints[k])] = static_cast<int>(k);
  // Side of every joint: inherited from its parent, set at the left/right hips and shoulders.
  std::vector<int> side_of(static_cast<std::size_t>(all), 0);
  for (int j = 0; j < all; ++j) {
    const int p = clip.skeleton.parents[static_cast<std::size_t>(j)];
    int s = p >= 0 ? side_of[static_cast<std::size_t>(p)] : 0;
    if (j == clip.profile.left_hip.index || j == clip.profile.left_shoulder.index) s = 1;
    if (j == clip.profile.right_hip.index || j == clip.profile.right_shoulder.index) s = 2;
    side_of[static_cast<std::size_t>(j)] = s;
  }
  for (int j : joints) {
    const int p = clip.skeleton.parents[static_cast<std::size_t>(j)];
    v->joint_names.push_back(clip.skeleton.names[static_cast<std::size_t>(j)]);
    v->parents.push_back(p >= 0 ? index_of[static_cast<std::size_t>(p)] : -1);
    v->side.push_back(side_of[static_cast<std::size_t>(j)]);
  }
  const std::array<int, 4> contact = clip.profile.contact_joints();
  for (std::size_t c = 0; c < 4; ++c) v->contact_joints[c] = index_of[static_cast<std::size_t>(contact[c])];
  const int frames = clip.frames();
  v->positions.reserve(static_cast<std::size_t>(frames) * joints.size());
  for (int f = 0; f < frames; ++f) {
    for (int j : joints) v->positions.push_back(clip.global.position[clip.global.index(f, j)].cast<float>());
  }
}

// The automatic gait of a clip whose labels come from elsewhere (annotation files, overrides):
// the rules of the label stage on its stored contacts over the flat floor, default options.
std::vector<float> AutomaticGait(const pipeline::CanonicalClip& clip, std::span<const float> contacts) {
  const int frames = clip.frames();
  std::vector<Eigen::Vector3d> hips(static_cast<std::size_t>(frames)), head(static_cast<std::size_t>(frames));
  for (int f = 0; f < frames; ++f) {
    hips[static_cast<std::size_t>(f)] = clip.global.position[clip.global.index(f, clip.profile.hips.index)];
    head[static_cast<std::size_t>(f)] = clip.global.position[clip.global.index(f, clip.profile.head.index)];
  }
  const std::vector<double> ground(static_cast<std::size_t>(frames),
                                   features::FlatFloorHeight(clip.global, clip.skeleton, clip.profile));
  features::GaitInputs in;
  in.frames = frames;
  in.fps = clip.fps;
  in.hips = hips;
  in.head = head;
  in.contacts = contacts;
  in.ground_m = ground;
  std::vector<float> gait;
  features::AutoGait(in, features::GaitOptions{}, &gait);
  return gait;
}

}  // namespace

Status LoadViewClip(const formats::Config& config, const std::string& id, int variant, ViewClip* out) {
  const std::string& work = config.output.work;
  const std::string clip_path = pipeline::ClipPath(work, id);
  std::error_code ec;
  const bool plausible = !id.empty() && id.find('/') == std::string::npos && id != "." && id != "..";
  if (!plausible || !std::filesystem::is_regular_file(clip_path, ec)) {
    const std::vector<std::string> ids = ListClipIds(work);
    std::string list;
    for (std::size_t i = 0; i < ids.size() && i < 20; ++i) list += (i ? ", " : "") + ids[i];
    if (ids.size() > 20) list += ", ... (" + std::to_string(ids.size()) + " in all)";
    return Status::Error(ErrorKind::kConfig, "--clip '" + id + "': no such clip in the work directory " + work +
                                                 " (clips: " + (ids.empty() ? "none; run mocapforge build first" : list) +
                                                 ")");
  }
  ViewClip v;
  if (Status s = LoadRenderClip(config, id, variant, &v.render); !s.ok()) return s;
  auto clip = std::make_unique<pipeline::CanonicalClip>();
  if (Status s = pipeline::ReadClip(clip_path, clip.get()); !s.ok()) {
    return Status::Error(ErrorKind::kBadInput, clip_path + ": " + s.message());
  }
  TakePose(*clip, &v);
  const std::string labels_path = pipeline::LabelsPath(work, id);
  pipeline::ClipLabels labels;
  if (Status s = pipeline::ReadLabels(labels_path, &labels); !s.ok()) {
    return Status::Error(ErrorKind::kBadInput, labels_path + ": " + s.message());
  }
  v.phase = std::move(labels.phase);
  std::unique_ptr<formats::H5Reader> reader;
  if (formats::H5Reader::Open(labels_path, &reader).ok()) {
    std::string source;
    if (reader->GetAttribute("/", "gait_source", &source).ok() && !source.empty()) v.gait_source = source;
  }
  if (v.gait_source != "auto") v.auto_gait = AutomaticGait(*clip, v.render.contacts);
  v.trajectory_step = std::max(1, static_cast<int>(std::lround(clip->fps / 6.0)));  // as features/rows.cc
  if (Status s = v.Check(); !s.ok()) return s;
  *out = std::move(v);
  return Status::Ok();
}

// ---------------------------------------------------------------------------------------------
// The page's data

namespace {

using Json = nlohmann::json;

std::string Bytes64(const std::vector<std::uint8_t>& bytes) { return EncodeBase64(bytes); }

// One byte per frame: the dominant gait class.
std::string GaitBytes(std::span<const float> gait, int frames) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(frames));
  for (int f = 0; f < frames; ++f) {
    out[static_cast<std::size_t>(f)] = static_cast<std::uint8_t>(features::DominantGait(gait.subspan(
        static_cast<std::size_t>(f) * features::kGaitClasses, features::kGaitClasses)));
  }
  return Bytes64(out);
}

struct Box3 {
  std::array<float, 3> lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  void Grow(const Eigen::Vector3f& p) {
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(p[k])) continue;
      lo[static_cast<std::size_t>(k)] = std::min(lo[static_cast<std::size_t>(k)], p[k]);
      hi[static_cast<std::size_t>(k)] = std::max(hi[static_cast<std::size_t>(k)], p[k]);
    }
  }
};

// The height map of the page: the variant's map cropped to the joints' box plus the margin,
// block-averaged to at most max_map_cells along each side; heights as uint16 over [lo, hi],
// 65535 = no terrain.
Json MapJson(const RenderClip& c, const Box3& box, const ViewOptions& o) {
  if (c.map_heights.empty() || c.map_width < 1 || c.map_depth < 1) return nullptr;
  const double cell = c.map_cell_m, m = o.map_margin_m;
  const double x_lo = box.lo[0], x_hi = box.hi[0], z_lo = box.lo[2], z_hi = box.hi[2];
  const int ix0 = std::clamp(static_cast<int>(std::floor((x_lo - m - c.map_origin_x) / cell)), 0, c.map_width - 1);
  const int ix1 = std::clamp(static_cast<int>(std::ceil((x_hi + m - c.map_origin_x) / cell)), ix0, c.map_width - 1);
  const int iz0 = std::clamp(static_cast<int>(std::floor((z_lo - m - c.map_origin_z) / cell)), 0, c.map_depth - 1);
  const int iz1 = std::clamp(static_cast<int>(std::ceil((z_hi + m - c.map_origin_z) / cell)), iz0, c.map_depth - 1);
  const int n = std::max(ix1 - ix0 + 1, iz1 - iz0 + 1);
  const int step = std::max(1, (n + o.max_map_cells - 1) / o.max_map_cells);
  const int nx = (ix1 - ix0) / step + 1, nz = (iz1 - iz0) / step + 1;
  std::vector<float> h(static_cast<std::size_t>(nx) * static_cast<std::size_t>(nz), NAN);
  float lo = INFINITY, hi = -INFINITY;
  for (int bz = 0; bz < nz; ++bz) {
    for (int bx = 0; bx < nx; ++bx) {
      double sum = 0.0;
      int count = 0;
      for (int z = iz0 + bz * step; z < std::min(iz0 + (bz + 1) * step, iz1 + 1); ++z) {
        for (int x = ix0 + bx * step; x < std::min(ix0 + (bx + 1) * step, ix1 + 1); ++x) {
          const float v = c.map_heights[static_cast<std::size_t>(z) * static_cast<std::size_t>(c.map_width) +
                                        static_cast<std::size_t>(x)];
          if (std::isfinite(v)) {
            sum += static_cast<double>(v);
            ++count;
          }
        }
      }
      if (count == 0) continue;
      const float mean = static_cast<float>(sum / count);
      h[static_cast<std::size_t>(bz) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(bx)] = mean;
      lo = std::min(lo, mean);
      hi = std::max(hi, mean);
    }
  }
  if (!std::isfinite(lo)) return nullptr;
  const double low = lo, range = hi > lo ? static_cast<double>(hi) - low : 1.0;
  std::vector<std::uint8_t> bytes;
  bytes.reserve(h.size() * 2);
  for (float v : h) {
    const long q = std::isfinite(v) ? std::lround((static_cast<double>(v) - low) / range * 65534.0) : 65535;
    bytes.push_back(static_cast<std::uint8_t>(q & 0xFF));
    bytes.push_back(static_cast<std::uint8_t>(q >> 8));
  }
  // Cell (bx, bz) is centred at the mean of its source cells' centres.
  return Json{{"width", nx},
              {"depth", nz},
              {"origin_x", c.map_origin_x + (ix0 + 0.5 * (step - 1)) * cell},
              {"origin_z", c.map_origin_z + (iz0 + 0.5 * (step - 1)) * cell},
              {"cell_m", cell * step},
              {"lo", lo},
              {"hi", hi},
              {"heights_u16", Bytes64(bytes)}};
}

}  // namespace

std::string ViewDataJson(const ViewClip& v, const ViewOptions& o) {
  const RenderClip& c = v.render;
  const int frames = c.frames;
  Box3 box;
  for (const Eigen::Vector3f& p : v.positions) box.Grow(p);
  for (const Eigen::Vector2d& p : c.root_xz) box.Grow(Eigen::Vector3f(static_cast<float>(p.x()), box.lo[1], static_cast<float>(p.y())));
  // Planar: all x, then all y, then all z, each over its own side of the box.
  std::array<std::vector<float>, 3> axis;
  for (std::vector<float>& a : axis) a.reserve(v.positions.size());
  for (const Eigen::Vector3f& p : v.positions) {
    for (std::size_t k = 0; k < 3; ++k) axis[k].push_back(p[static_cast<int>(k)]);
  }
  std::vector<float> root_x, root_z, facing;
  for (int f = 0; f < frames; ++f) {
    const std::size_t u = static_cast<std::size_t>(f);
    root_x.push_back(static_cast<float>(c.root_xz[u].x()));
    root_z.push_back(static_cast<float>(c.root_xz[u].y()));
    facing.push_back(static_cast<float>(std::atan2(c.facing_xz[u].x(), c.facing_xz[u].y())));
  }
  std::vector<std::uint8_t> contacts(static_cast<std::size_t>(frames)), phase(static_cast<std::size_t>(frames));
  for (int f = 0; f < frames; ++f) {
    const std::size_t u = static_cast<std::size_t>(f);
    for (int j = 0; j < 4; ++j) {
      if (c.contacts[u * 4 + static_cast<std::size_t>(j)] >= 0.5f) contacts[u] |= static_cast<std::uint8_t>(1u << j);
    }
    const double p = std::isfinite(v.phase[u]) ? v.phase[u] - std::floor(v.phase[u]) : 0.0;
    phase[u] = static_cast<std::uint8_t>(std::lround(p * 256.0) & 255);
  }
  constexpr float kPi = 3.14159265358979f;
  Json segments = Json::array();
  for (const RenderClip::Segment& s : c.segments) {
    segments.push_back({{"begin", s.begin}, {"end", s.end}, {"flat", s.flat}, {"label", s.label}});
  }
  Json gait = Json::array();
  gait.push_back({{"name", v.gait_source == "auto" ? std::string("automatic") : v.gait_source}, {"classes_u8", GaitBytes(c.gait, frames)}});
  if (!v.auto_gait.empty()) gait.push_back({{"name", "automatic"}, {"classes_u8", GaitBytes(v.auto_gait, frames)}});
  const Json map = MapJson(c, box, o);
  return Json{{"format", "mocapforge-view"},
              {"format_version", 1},
              {"id", c.id},
              {"source", c.source},
              {"fps", c.fps},
              {"frames", frames},
              {"joints", v.joint_names},
              {"parents", v.parents},
              {"side", v.side},
              {"contact_joints", v.contact_joints},
              {"box_lo", box.lo},
              {"box_hi", box.hi},
              {"x_i16", Bytes64(QuantiseInt16(axis[0], box.lo[0], box.hi[0]))},
              {"y_i16", Bytes64(QuantiseInt16(axis[1], box.lo[1], box.hi[1]))},
              {"z_i16", Bytes64(QuantiseInt16(axis[2], box.lo[2], box.hi[2]))},
              {"root_x_i16", Bytes64(QuantiseInt16(root_x, box.lo[0], box.hi[0]))},
              {"root_z_i16", Bytes64(QuantiseInt16(root_z, box.lo[2], box.hi[2]))},
              {"facing_i16", Bytes64(QuantiseInt16(facing, -kPi, kPi))},
              {"contacts_u8", Bytes64(contacts)},
              {"phase_u8", Bytes64(phase)},
              {"gait", gait},
              {"gait_classes", {"stand", "walk", "jog", "jump", "crouch"}},
              {"trajectory_step", v.trajectory_step},
              {"terrain",
               {{"mode", c.terrain_mode}, {"variant", c.variant}, {"variants", c.variants}, {"floor_m", c.floor_m},
                {"map", map}, {"segments", segments}}}}
      .dump();
}

// ---------------------------------------------------------------------------------------------
// The page

std::string MakeViewPage(const ViewClip& v, const ViewOptions& o) {
  const RenderClip& c = v.render;
  // JSON text inside <script>: "</" would end the element, "<\/" is the same JSON string.
  std::string data;
  const std::string json = ViewDataJson(v, o);
  data.reserve(json.size() + 64);
  for (std::size_t i = 0; i < json.size(); ++i) {
    data += json[i];
    if (json[i] == '<' && i + 1 < json.size() && json[i + 1] == '/') data += '\\';
  }
  char duration[32];
  std::snprintf(duration, sizeof duration, "%.2f", (c.frames - 1) / c.fps);
  const std::string terrain = c.terrain_mode == "floor"
                                  ? std::string("no terrain file: the flat floor estimate")
                                  : c.terrain_mode + " terrain, variant " + std::to_string(c.variant) + " of " +
                                        std::to_string(c.variants) + " (0-based)";
  std::string h;
  h.reserve(data.size() + 4096);
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  h += "<title>" + HtmlEscape(c.id + " (mocapforge view)") + "</title>\n";
  h += "<style>\n" + std::string(kViewPageStyle) + "</style>\n";
  h += "<script>\n" + std::string(kViewPageErrorHook) + "</script>\n</head>\n<body>\n";
  h += "<header><h1>" + HtmlEscape(c.id) + "</h1><p class=\"info\">" + HtmlEscape(c.source) + " &middot; " +
       std::to_string(c.frames) + " frames at " + std::to_string(static_cast<int>(std::lround(c.fps))) + " fps (" +
       duration + " s) &middot; " + HtmlEscape(terrain) + " &middot; gait: " + HtmlEscape(v.gait_source) +
       "</p></header>\n";
  h += "<div id=\"stage\"><canvas id=\"view\" width=\"1160\" height=\"520\"></canvas></div>\n";
  h += "<div id=\"controls\"><button id=\"play\" type=\"button\">Play</button>\n"
       "<label>speed <select id=\"speed\"><option>0.25</option><option>0.5</option>"
       "<option selected>1</option><option>2</option><option>4</option></select></label>\n"
       "<input id=\"scrub\" type=\"range\" min=\"0\" max=\"" +
       std::to_string(c.frames - 1) + "\" value=\"0\" step=\"1\">\n<span id=\"counter\"></span></div>\n";
  h += "<canvas id=\"timeline\" width=\"1160\" height=\"176\"></canvas>\n";
  h += "<p class=\"help\">Drag to orbit, wheel to zoom; space plays or pauses, arrow keys step a frame; "
       "click or drag the timeline to seek; <code>#frame=N</code> in the address opens frame N paused.</p>\n";
  h += "<pre id=\"errors\" hidden></pre>\n<div id=\"status\" data-ready=\"0\"></div>\n";
  h += "<script type=\"application/json\" id=\"clip-data\">" + data + "</script>\n";
  h += "<script>\n" + std::string(kViewPageScript) + "</script>\n</body>\n</html>\n";
  return h;
}

}  // namespace mocapforge::inspect
