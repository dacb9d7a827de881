// SVG render of one clip (docs/render.md). The page is built as one string; every number is
// written with std::to_chars (locale-independent), every text through EscapeXml.
#include "inspect/render.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "features/gait.h"
#include "features/root_frame.h"
#include "features/rows.h"
#include "formats/h5_file.h"
#include "pipeline/clip_store.h"
#include "pipeline/label.h"
#include "pipeline/terrain_stage.h"

namespace mocapforge::inspect {

// ---------------------------------------------------------------------------------------------
// Helpers

std::vector<ContactRun> ContactRuns(std::span<const float> contacts, int frames) {
  std::vector<ContactRun> runs;
  if (frames <= 0 || contacts.size() < static_cast<std::size_t>(frames) * kRenderContactJoints) return runs;
  for (int j = 0; j < kRenderContactJoints; ++j) {
    int begin = -1;
    for (int f = 0; f <= frames; ++f) {
      const bool down =
          f < frames &&
          contacts[static_cast<std::size_t>(f) * kRenderContactJoints + static_cast<std::size_t>(j)] >= 0.5f;
      if (down && begin < 0) begin = f;
      if (!down && begin >= 0) {
        runs.push_back({j, begin, f});
        begin = -1;
      }
    }
  }
  return runs;
}

std::vector<int> DecimatePolyline(std::span<const Eigen::Vector2d> points, double tolerance) {
  const int n = static_cast<int>(points.size());
  if (n <= 2) {
    std::vector<int> all(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) all[static_cast<std::size_t>(i)] = i;
    return all;
  }
  std::vector<char> keep(static_cast<std::size_t>(n), 0);
  keep.front() = keep.back() = 1;
  std::vector<std::pair<int, int>> stack = {{0, n - 1}};  // iterative: no recursion depth limit
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    if (b - a < 2) continue;
    const Eigen::Vector2d p = points[static_cast<std::size_t>(a)];
    const Eigen::Vector2d d = points[static_cast<std::size_t>(b)] - p;
    const double len2 = d.squaredNorm();
    double worst = -1.0;
    int worst_i = -1;
    for (int i = a + 1; i < b; ++i) {
      const Eigen::Vector2d q = points[static_cast<std::size_t>(i)] - p;
      double dist2;
      if (len2 <= 0.0) {
        dist2 = q.squaredNorm();
      } else {
        const double t = std::clamp(q.dot(d) / len2, 0.0, 1.0);
        dist2 = (q - t * d).squaredNorm();
      }
      if (dist2 > worst) {
        worst = dist2;
        worst_i = i;
      }
    }
    if (worst > tolerance * tolerance) {
      keep[static_cast<std::size_t>(worst_i)] = 1;
      stack.push_back({a, worst_i});
      stack.push_back({worst_i, b});
    }
  }
  std::vector<int> kept;
  for (int i = 0; i < n; ++i) {
    if (keep[static_cast<std::size_t>(i)]) kept.push_back(i);
  }
  return kept;
}

namespace {

// Length of the valid UTF-8 sequence at text[i], or 0 when it is not one (overlong forms,
// surrogates and code points above U+10FFFF are invalid).
std::size_t Utf8Length(std::string_view text, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char c = b(i);
  std::size_t len = 0;
  std::uint32_t cp = 0;
  if (c < 0x80) return 1;
  if (c >= 0xC2 && c <= 0xDF) {
    len = 2;
    cp = c & 0x1Fu;
  } else if (c >= 0xE0 && c <= 0xEF) {
    len = 3;
    cp = c & 0x0Fu;
  } else if (c >= 0xF0 && c <= 0xF4) {
    len = 4;
    cp = c & 0x07u;
  } else {
    return 0;
  }
  if (i + len > text.size()) return 0;
  for (std::size_t k = 1; k < len; ++k) {
    if ((b(i + k) & 0xC0u) != 0x80u) return 0;
    cp = (cp << 6) | (b(i + k) & 0x3Fu);
  }
  if ((len == 3 && cp < 0x800) || (len == 4 && (cp < 0x10000 || cp > 0x10FFFF))) return 0;
  if (cp >= 0xD800 && cp <= 0xDFFF) return 0;
  if (cp == 0xFFFE || cp == 0xFFFF) return 0;  // not XML characters
  return len;
}

}  // namespace

std::string EscapeXml(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const char c = text[i];
    const std::size_t len = Utf8Length(text, i);
    if (len == 0) {
      out += '?';
      ++i;
      continue;
    }
    if (len > 1) {
      out.append(text.substr(i, len));
      i += len;
      continue;
    }
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n') {
          out += '?';
        } else {
          out += c;
        }
    }
    ++i;
  }
  return out;
}

std::vector<int> FacingFrames(int frames, double fps, double interval_s) {
  std::vector<int> out;
  const int step = std::max(1, static_cast<int>(std::lround(interval_s * fps)));
  for (int f = 0; f < frames; f += step) out.push_back(f);
  return out;
}

Status RenderClip::Check() const {
  std::string problems;
  const auto need = [&](bool ok, const std::string& what) {
    if (!ok) problems += (problems.empty() ? "" : "; ") + what;
  };
  const std::size_t f = static_cast<std::size_t>(std::max(frames, 0));
  need(frames >= 1, "frames >= 1");
  need(fps > 0.0 && std::isfinite(fps), "fps > 0");
  need(root_xz.size() == f && facing_xz.size() == f, "root_xz and facing_xz have one entry per frame");
  need(joints.size() == f * 4, "joints has 4 entries per frame");
  need(contacts.size() == f * 4, "contacts has 4 values per frame");
  need(gait.size() == f * static_cast<std::size_t>(features::kGaitClasses), "gait has 5 values per frame");
  need(feet_terrain_m.size() == f * 4, "feet_terrain_m has 4 values per frame");
  need(map_width >= 0 && map_depth >= 0 &&
           map_heights.size() == static_cast<std::size_t>(map_width) * static_cast<std::size_t>(map_depth),
       "map_heights has map_depth * map_width values");
  need(map_heights.empty() || map_cell_m > 0.0, "map_cell_m > 0");
  need(variant >= 0 && variant < std::max(variants, 1), "0 <= variant < variants");
  for (const Segment& s : segments)
    need(s.begin >= 0 && s.begin <= s.end && s.end <= frames, "segments within the frames");
  if (problems.empty()) return Status::Ok();
  return Status::Error(ErrorKind::kInternal, "render input '" + id + "': expected " + problems);
}

Status RenderOptions::Check() const {
  std::string problems;
  const auto need = [&](bool ok, const char* what) {
    if (!ok) problems += std::string(problems.empty() ? "" : "; ") + what;
  };
  need(width_px >= 900.0 && width_px <= 10000.0, "render width_px in [900, 10000]");
  need(facing_interval_s > 0.0, "facing_interval_s > 0");
  need(tolerance_px >= 0.0, "tolerance_px >= 0");
  need(max_map_cells >= 2, "max_map_cells >= 2");
  need(height_levels >= 2 && height_levels <= 256, "height_levels in [2, 256]");
  if (problems.empty()) return Status::Ok();
  return Status::Error(ErrorKind::kInternal, "render options: expected " + problems);
}

// ---------------------------------------------------------------------------------------------
// SVG writing

namespace {

constexpr std::array<const char*, 4> kJointLabel = {"left heel", "left toe", "right heel", "right toe"};
constexpr std::array<const char*, 4> kJointShort = {"L heel", "L toe", "R heel", "R toe"};
constexpr std::array<const char*, 4> kJointClass = {"left heel", "left toe", "right heel", "right toe"};
constexpr const char* kLeftColour = "#1f5fae";
constexpr const char* kRightColour = "#d1495b";
constexpr std::array<const char*, 5> kGaitName = {"stand", "walk", "jog", "jump", "crouch"};
constexpr std::array<const char*, 5> kGaitColour = {"#bdbdbd", "#8cc084", "#f5a65b", "#b48ecf", "#c9a27e"};
constexpr const char* kFont = "DejaVu Sans, Liberation Sans, Arial, Helvetica, sans-serif";

const char* SideColour(int joint) { return joint < 2 ? kLeftColour : kRightColour; }

// Shortest fixed text with at most `decimals` decimals ("12.5", "3", "-0.25"); never "-0".
std::string Num(double v, int decimals = 1) {
  if (!std::isfinite(v)) v = 0.0;
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  std::string s(buf, r.ptr);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

// Fixed text with exactly `decimals` decimals.
std::string Fixed(double v, int decimals) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, std::isfinite(v) ? v : 0.0, std::chars_format::fixed, decimals);
  std::string out(buf, r.ptr);
  if (out[0] == '-' && out.find_first_not_of("-0.") == std::string::npos) out.erase(0, 1);  // never "-0.000"
  return out;
}

// A "nice" tick step (1, 2, 2.5 or 5 times a power of ten) giving about `target` ticks.
double NiceStep(double range, double target) {
  if (!(range > 0.0)) return 1.0;
  const double raw = range / std::max(target, 1.0);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10.0 * p;
}

int DecimalsFor(double step) {
  int d = 0;
  while (d < 4 && std::fabs(step * std::pow(10.0, d) - std::round(step * std::pow(10.0, d))) > 1e-6) ++d;
  return d;
}

// The height ramp: pale green low, through sand, to brown high. t in [0, 1].
std::string RampColour(double t) {
  static constexpr double kStops[][4] = {{0.00, 0x9c, 0xc9, 0xa6},
                                         {0.30, 0xd3, 0xe6, 0xb4},
                                         {0.55, 0xf3, 0xe3, 0xa6},
                                         {0.80, 0xdc, 0xb5, 0x84},
                                         {1.00, 0xb0, 0x84, 0x62}};
  t = std::clamp(t, 0.0, 1.0);
  int k = 0;
  while (k < 3 && t > kStops[k + 1][0]) ++k;
  const double u = (t - kStops[k][0]) / (kStops[k + 1][0] - kStops[k][0]);
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x",
                static_cast<int>(std::lround(kStops[k][1] + u * (kStops[k + 1][1] - kStops[k][1]))),
                static_cast<int>(std::lround(kStops[k][2] + u * (kStops[k + 1][2] - kStops[k][2]))),
                static_cast<int>(std::lround(kStops[k][3] + u * (kStops[k + 1][3] - kStops[k][3]))));
  return buf;
}

struct Box {
  double x = 0, y = 0, w = 0, h = 0;
};

class Page {
 public:
  std::string s;
  void Text(double x, double y, std::string_view text, double size, std::string_view extra = {}) {
    s += "<text x=\"" + Num(x) + "\" y=\"" + Num(y) + "\" font-size=\"" + Num(size) + "\"";
    if (!extra.empty()) {
      s += ' ';
      s += extra;
    }
    s += '>';
    s += EscapeXml(text);
    s += "</text>\n";
  }
  void Rect(const Box& b, std::string_view attrs) {
    s += "<rect x=\"" + Num(b.x) + "\" y=\"" + Num(b.y) + "\" width=\"" + Num(b.w) + "\" height=\"" + Num(b.h) + "\" ";
    s += attrs;
    s += "/>\n";
  }
  void Line(double x1, double y1, double x2, double y2, std::string_view attrs) {
    s += "<line x1=\"" + Num(x1) + "\" y1=\"" + Num(y1) + "\" x2=\"" + Num(x2) + "\" y2=\"" + Num(y2) + "\" ";
    s += attrs;
    s += "/>\n";
  }
  // A polyline through the points, decimated to `tolerance` pixels.
  void Polyline(std::span<const Eigen::Vector2d> px, double tolerance, std::string_view attrs) {
    const std::vector<int> kept = DecimatePolyline(px, tolerance);
    s += "<polyline ";
    s += attrs;
    s += " data-source-points=\"" + std::to_string(px.size()) + "\" points=\"";
    for (std::size_t k = 0; k < kept.size(); ++k) {
      const Eigen::Vector2d& p = px[static_cast<std::size_t>(kept[k])];
      if (k) s += ' ';
      s += Num(p.x()) + "," + Num(p.y());
    }
    s += "\"/>\n";
  }
};

// The clip's top-down view rectangle in world metres, with the page box it maps to.
struct TopDown {
  Box box;
  double x0 = 0, z0 = 0, scale = 1;  // px per metre
  double X(double x) const { return box.x + (x - x0) * scale; }
  double Y(double z) const { return box.y + (z - z0) * scale; }
  Eigen::Vector2d P(const Eigen::Vector2d& xz) const { return {X(xz.x()), Y(xz.y())}; }
  double x1() const { return x0 + box.w / scale; }
  double z1() const { return z0 + box.h / scale; }
};

TopDown FitTopDown(const RenderClip& c, const Box& box) {
  double lo_x = INFINITY, hi_x = -INFINITY, lo_z = INFINITY, hi_z = -INFINITY;
  const auto grow = [&](double x, double z) {
    if (!std::isfinite(x) || !std::isfinite(z)) return;
    lo_x = std::min(lo_x, x);
    hi_x = std::max(hi_x, x);
    lo_z = std::min(lo_z, z);
    hi_z = std::max(hi_z, z);
  };
  for (const Eigen::Vector2d& p : c.root_xz) grow(p.x(), p.y());
  for (const Eigen::Vector3d& p : c.joints) grow(p.x(), p.z());
  if (!std::isfinite(lo_x)) lo_x = hi_x = lo_z = hi_z = 0.0;
  constexpr double kMargin = 0.8, kMinExtent = 3.0;
  double cx = 0.5 * (lo_x + hi_x), cz = 0.5 * (lo_z + hi_z);
  double ex = std::max(hi_x - lo_x + 2 * kMargin, kMinExtent);
  double ez = std::max(hi_z - lo_z + 2 * kMargin, kMinExtent);
  // Same scale on both axes; the view grows along one axis to fill the box.
  const double scale = std::min(box.w / ex, box.h / ez);
  ex = box.w / scale;
  ez = box.h / scale;
  TopDown t;
  t.box = box;
  t.scale = scale;
  t.x0 = cx - 0.5 * ex;
  t.z0 = cz - 0.5 * ez;
  return t;
}

// Map cells within the view, block-averaged so that at most max_cells lie along each side.
struct ViewMap {
  int nx = 0, nz = 0;
  double x0 = 0, z0 = 0, cell = 0;  // edges of cell (0, 0), cell size (m)
  std::vector<double> h;            // [nz][nx], NaN = none
  double lo = 0, hi = 0;            // finite range
  bool any = false;
};

ViewMap ViewOfMap(const RenderClip& c, const TopDown& t, int max_cells) {
  ViewMap v;
  if (c.map_heights.empty()) return v;
  const double cell = c.map_cell_m;
  // Sample (ix, iz) covers [origin + (ix - 0.5) cell, origin + (ix + 0.5) cell].
  const int ix0 = std::max(0, static_cast<int>(std::floor((t.x0 - c.map_origin_x) / cell + 0.5)));
  const int ix1 = std::min(c.map_width - 1, static_cast<int>(std::ceil((t.x1() - c.map_origin_x) / cell - 0.5)));
  const int iz0 = std::max(0, static_cast<int>(std::floor((t.z0 - c.map_origin_z) / cell + 0.5)));
  const int iz1 = std::min(c.map_depth - 1, static_cast<int>(std::ceil((t.z1() - c.map_origin_z) / cell - 0.5)));
  if (ix1 < ix0 || iz1 < iz0) return v;
  const int n = std::max(ix1 - ix0 + 1, iz1 - iz0 + 1);
  const int f = std::max(1, (n + max_cells - 1) / max_cells);
  v.nx = (ix1 - ix0 + f) / f;
  v.nz = (iz1 - iz0 + f) / f;
  v.cell = cell * f;
  v.x0 = c.map_origin_x + (ix0 - 0.5) * cell;
  v.z0 = c.map_origin_z + (iz0 - 0.5) * cell;
  v.h.assign(static_cast<std::size_t>(v.nx) * static_cast<std::size_t>(v.nz), NAN);
  v.lo = INFINITY;
  v.hi = -INFINITY;
  for (int bz = 0; bz < v.nz; ++bz) {
    for (int bx = 0; bx < v.nx; ++bx) {
      double sum = 0.0;
      int count = 0;
      for (int iz = iz0 + bz * f; iz < std::min(iz0 + (bz + 1) * f, iz1 + 1); ++iz) {
        for (int ix = ix0 + bx * f; ix < std::min(ix0 + (bx + 1) * f, ix1 + 1); ++ix) {
          const float h = c.map_heights[static_cast<std::size_t>(iz) * static_cast<std::size_t>(c.map_width) +
                                        static_cast<std::size_t>(ix)];
          if (std::isfinite(h)) {
            sum += static_cast<double>(h);
            ++count;
          }
        }
      }
      if (count == 0) continue;
      const double h = sum / count;
      v.h[static_cast<std::size_t>(bz) * static_cast<std::size_t>(v.nx) + static_cast<std::size_t>(bx)] = h;
      v.lo = std::min(v.lo, h);
      v.hi = std::max(v.hi, h);
      v.any = true;
    }
  }
  return v;
}

// Height range of the colour ramp: the drawn map cells, else the floor. A range under 2 cm is
// drawn as one flat colour.
struct HeightRange {
  double lo = 0, hi = 0;
  bool flat = true;
  int Level(double h, int levels) const {
    if (flat) return levels / 2;
    return std::clamp(static_cast<int>(std::floor((h - lo) / (hi - lo) * levels)), 0, levels - 1);
  }
};

// Returns the bottom of the height legend.
double DrawTopDown(const RenderClip& c, const RenderOptions& o, const TopDown& t, const Box& legend, Page* pg) {
  std::string& s = pg->s;
  const Box& b = t.box;
  s += "<g id=\"topdown\">\n";
  s += "<clipPath id=\"topdown-clip\"><rect x=\"" + Num(b.x) + "\" y=\"" + Num(b.y) + "\" width=\"" + Num(b.w) +
       "\" height=\"" + Num(b.h) + "\"/></clipPath>\n";
  pg->Rect(b, "fill=\"#eeeeee\"");

  // Terrain: one rect per horizontal run of cells of one colour level.
  const ViewMap vm = ViewOfMap(c, t, o.max_map_cells);
  HeightRange range;
  if (vm.any) {
    range.lo = vm.lo;
    range.hi = vm.hi;
  } else {
    range.lo = range.hi = c.floor_m;
  }
  range.flat = !(range.hi - range.lo >= 0.02);
  const int levels = o.height_levels;
  int map_rects = 0;
  s += "<g id=\"terrain-map\" clip-path=\"url(#topdown-clip)\" shape-rendering=\"crispEdges\">\n";
  if (!vm.any) {
    pg->Rect(b, "class=\"map-cell\" fill=\"" + RampColour((range.Level(c.floor_m, levels) + 0.5) / levels) + "\"");
    ++map_rects;
  } else {
    for (int z = 0; z < vm.nz; ++z) {
      int x = 0;
      while (x < vm.nx) {
        const double h =
            vm.h[static_cast<std::size_t>(z) * static_cast<std::size_t>(vm.nx) + static_cast<std::size_t>(x)];
        if (!std::isfinite(h)) {
          ++x;
          continue;
        }
        const int level = range.Level(h, levels);
        int end = x + 1;
        while (end < vm.nx) {
          const double h2 =
              vm.h[static_cast<std::size_t>(z) * static_cast<std::size_t>(vm.nx) + static_cast<std::size_t>(end)];
          if (!std::isfinite(h2) || range.Level(h2, levels) != level) break;
          ++end;
        }
        // Rects overlap their neighbours by a fraction of a pixel so no seam shows.
        const double px0 = t.X(vm.x0 + x * vm.cell), px1 = t.X(vm.x0 + end * vm.cell);
        const double py0 = t.Y(vm.z0 + z * vm.cell), py1 = t.Y(vm.z0 + (z + 1) * vm.cell);
        pg->Rect({px0, py0, px1 - px0 + 0.4, py1 - py0 + 0.4}, "fill=\"" + RampColour((level + 0.5) / levels) + "\"");
        ++map_rects;
        x = end;
      }
    }
  }
  s += "</g>\n";

  // Grid every metre (or coarser), light, under the trajectory.
  {
    const double step = NiceStep(std::max(t.x1() - t.x0, t.z1() - t.z0), 8.0) >= 1.0
                            ? NiceStep(std::max(t.x1() - t.x0, t.z1() - t.z0), 8.0)
                            : 1.0;
    s += "<g id=\"grid\" stroke=\"#ffffff\" stroke-opacity=\"0.55\" stroke-width=\"0.8\">\n";
    for (double x = std::ceil(t.x0 / step) * step; x <= t.x1(); x += step) pg->Line(t.X(x), b.y, t.X(x), b.y + b.h, "");
    for (double z = std::ceil(t.z0 / step) * step; z <= t.z1(); z += step) pg->Line(b.x, t.Y(z), b.x + b.w, t.Y(z), "");
    s += "</g>\n";
  }

  // Trajectory, with a dot and the time every few seconds.
  std::vector<Eigen::Vector2d> px(c.root_xz.size());
  for (std::size_t i = 0; i < px.size(); ++i) px[i] = t.P(c.root_xz[i]);
  pg->Polyline(px, o.tolerance_px,
               "id=\"trajectory\" fill=\"none\" stroke=\"#222222\" stroke-width=\"2\" stroke-linejoin=\"round\" "
               "stroke-linecap=\"round\"");
  const double duration = (c.frames - 1) / c.fps;
  {
    const double step = std::max(1.0, NiceStep(duration, 6.0));
    s += "<g id=\"time-marks\" font-family=\"" + std::string(kFont) + "\">\n";
    std::vector<Eigen::Vector2d> labelled;  // a path that comes back: no label over another
    for (double tm = step; tm < duration - 0.25 * step; tm += step) {
      const int f = std::clamp(static_cast<int>(std::lround(tm * c.fps)), 0, c.frames - 1);
      const Eigen::Vector2d p = px[static_cast<std::size_t>(f)];
      s += "<circle cx=\"" + Num(p.x()) + "\" cy=\"" + Num(p.y()) + "\" r=\"2.5\" fill=\"#222222\"/>\n";
      bool free = true;
      for (const Eigen::Vector2d& q : labelled)
        free = free && (std::fabs(q.x() - p.x()) > 30 || std::fabs(q.y() - p.y()) > 14);
      if (!free) continue;
      labelled.push_back(p);
      pg->Text(p.x() + 5, p.y() - 5, Num(tm, DecimalsFor(step)) + " s", 10.5,
               "fill=\"#222222\" stroke=\"#ffffff\" stroke-width=\"2.5\" paint-order=\"stroke\"");
    }
    s += "</g>\n";
  }

  // Facing arrows: a fixed length on the page, so they read at any scale.
  s += "<g id=\"facing\" stroke=\"#00897b\" stroke-width=\"1.6\" fill=\"none\" stroke-linecap=\"round\">\n";
  for (int f : FacingFrames(c.frames, c.fps, o.facing_interval_s)) {
    const Eigen::Vector2d p = px[static_cast<std::size_t>(f)];
    Eigen::Vector2d d = c.facing_xz[static_cast<std::size_t>(f)];
    if (!(d.norm() > 1e-9)) d = {0.0, 1.0};
    d.normalize();  // page y = world z, so a world direction is a page direction
    const Eigen::Vector2d tip = p + 18.0 * d;
    const Eigen::Vector2d n(-d.y(), d.x());
    const Eigen::Vector2d h1 = tip - 5.5 * d + 3.5 * n, h2 = tip - 5.5 * d - 3.5 * n;
    s += "<path class=\"facing\" d=\"M" + Num(p.x()) + " " + Num(p.y()) + "L" + Num(tip.x()) + " " + Num(tip.y()) +
         "M" + Num(h1.x()) + " " + Num(h1.y()) + "L" + Num(tip.x()) + " " + Num(tip.y()) + "L" + Num(h2.x()) + " " +
         Num(h2.y()) + "\"/>\n";
  }
  s += "</g>\n";

  // Start and end.
  if (!px.empty()) {
    s += "<circle id=\"start\" cx=\"" + Num(px.front().x()) + "\" cy=\"" + Num(px.front().y()) +
         "\" r=\"6\" fill=\"#ffffff\" stroke=\"#2a9d4b\" stroke-width=\"2.5\"/>\n";
    pg->Rect({px.back().x() - 5, px.back().y() - 5, 10, 10}, "id=\"end\" fill=\"#222222\"");
  }

  // Footstep contacts: one marker per contact run at the joint's mean position over the run.
  s += "<g id=\"contacts-topdown\" stroke=\"#ffffff\" stroke-width=\"1\" fill-opacity=\"0.9\">\n";
  for (const ContactRun& run : ContactRuns(c.contacts, c.frames)) {
    Eigen::Vector2d m = Eigen::Vector2d::Zero();
    for (int f = run.begin; f < run.end; ++f) {
      const Eigen::Vector3d& p = c.joints[static_cast<std::size_t>(f) * 4 + static_cast<std::size_t>(run.joint)];
      m += Eigen::Vector2d(p.x(), p.z());
    }
    m /= (run.end - run.begin);
    const Eigen::Vector2d q = t.P(m);
    const std::string cls = std::string("contact-marker ") + kJointClass[static_cast<std::size_t>(run.joint)];
    const std::string title = "<title>" + std::string(kJointLabel[static_cast<std::size_t>(run.joint)]) + ", " +
                              Num(run.begin / c.fps, 2) + "-" + Num(run.end / c.fps, 2) + " s</title>";
    if (run.joint % 2 == 0) {  // heel: circle
      s += "<circle class=\"" + cls + "\" cx=\"" + Num(q.x()) + "\" cy=\"" + Num(q.y()) + "\" r=\"4.5\" fill=\"" +
           SideColour(run.joint) + "\">" + title + "</circle>\n";
    } else {  // toe: diamond
      s += "<path class=\"" + cls + "\" d=\"M" + Num(q.x()) + " " + Num(q.y() - 5) + "L" + Num(q.x() + 5) + " " +
           Num(q.y()) + "L" + Num(q.x()) + " " + Num(q.y() + 5) + "L" + Num(q.x() - 5) + " " + Num(q.y()) +
           "Z\" fill=\"" + SideColour(run.joint) + "\">" + title + "</path>\n";
    }
  }
  s += "</g>\n";
  pg->Rect(b, "fill=\"none\" stroke=\"#555555\" stroke-width=\"1\"");

  // Scale bar: bottom left, a nice length of about a fifth of the view.
  {
    const double width_m = t.x1() - t.x0;
    double len = NiceStep(width_m / 5.0, 1.0);
    const double bar_px = len * t.scale;
    const double x = b.x + 16, y = b.y + b.h - 22;
    s += "<g id=\"scale-bar\" font-family=\"" + std::string(kFont) + "\">\n";
    pg->Rect({x - 6, y - 18, bar_px + 46, 30}, "fill=\"#ffffff\" fill-opacity=\"0.8\" rx=\"3\"");
    pg->Rect({x, y, bar_px / 2, 6}, "fill=\"#222222\"");
    pg->Rect({x + bar_px / 2, y, bar_px / 2, 6}, "fill=\"#ffffff\" stroke=\"#222222\" stroke-width=\"1\"");
    const int dec = DecimalsFor(len);
    pg->Text(x, y - 4, "0", 11, "text-anchor=\"middle\"");
    pg->Text(x + bar_px / 2, y - 4, Num(len / 2, dec + 1), 11, "text-anchor=\"middle\"");
    pg->Text(x + bar_px, y - 4, Num(len, dec), 11, "text-anchor=\"middle\"");
    pg->Text(x + bar_px + 8, y + 7, "m", 11);
    s += "</g>\n";
  }

  // Axis indicator: top right. Seen from above (+y) with +x to the right, +z points down.
  {
    const double ox = b.x + b.w - 70, oy = b.y + 18;
    s += "<g id=\"axes\" font-family=\"" + std::string(kFont) + "\">\n";
    pg->Rect({ox - 12, oy - 10, 76, 68}, "fill=\"#ffffff\" fill-opacity=\"0.8\" rx=\"3\"");
    s += "<path d=\"M" + Num(ox) + " " + Num(oy) + "h36m-6 -4l6 4l-6 4M" + Num(ox) + " " + Num(oy) +
         "v36m-4 -6l4 6l4 -6\" stroke=\"#222222\" stroke-width=\"1.6\" fill=\"none\"/>\n";
    pg->Text(ox + 40, oy + 4, "+x", 12, "font-weight=\"bold\"");
    pg->Text(ox - 6, oy + 50, "+z", 12, "font-weight=\"bold\"");
    pg->Text(ox + 14, oy + 24, "from +y", 9.5, "fill=\"#555555\"");
    s += "</g>\n";
  }
  s += "</g>\n";

  // Height legend: the quantised ramp with ticks in metres.
  s += "<g id=\"height-legend\" font-family=\"" + std::string(kFont) + "\">\n";
  pg->Text(legend.x, legend.y, "terrain height (m, world y)", 12.5, "font-weight=\"bold\"");
  const double bar_x = legend.x, bar_y = legend.y + 12, bar_w = 22, bar_h = legend.h - 20;
  double legend_bottom = bar_y;
  if (range.flat) {
    const double h = vm.any ? 0.5 * (range.lo + range.hi) : c.floor_m;
    pg->Rect({bar_x, bar_y, bar_w, 22},
             "fill=\"" + RampColour((levels / 2 + 0.5) / levels) + "\" stroke=\"#555555\" stroke-width=\"0.8\"");
    pg->Text(bar_x + bar_w + 8, bar_y + 15, Num(h, 3) + " m (flat)", 12);
    legend_bottom = bar_y + 22;
  } else {
    for (int k = 0; k < levels; ++k) {  // top = high
      const double y0 = bar_y + bar_h * (levels - 1 - k) / levels;
      pg->Rect({bar_x, y0, bar_w, bar_h / levels + 0.4}, "fill=\"" + RampColour((k + 0.5) / levels) + "\"");
    }
    pg->Rect({bar_x, bar_y, bar_w, bar_h}, "fill=\"none\" stroke=\"#555555\" stroke-width=\"0.8\"");
    const double step = NiceStep(range.hi - range.lo, 5.0);
    const int dec = DecimalsFor(step);
    for (double v = std::ceil(range.lo / step - 1e-9) * step; v <= range.hi + 1e-9; v += step) {
      const double y = bar_y + bar_h * (range.hi - v) / (range.hi - range.lo);
      pg->Line(bar_x + bar_w, y, bar_x + bar_w + 5, y, "stroke=\"#555555\"");
      pg->Text(bar_x + bar_w + 8, y + 4, Num(v, dec), 11.5);
    }
    pg->Text(bar_x, bar_y + bar_h + 15, "range " + Num(range.lo, 3) + " to " + Num(range.hi, 3) + " m", 10.5,
             "fill=\"#555555\"");
    legend_bottom = bar_y + bar_h + 15;
  }
  s += "</g>\n";
  s += "<!-- terrain map: " + std::to_string(map_rects) + " rects -->\n";
  return legend_bottom;
}

// Side view: time on x; heights, contact bars, gait bands, segments.
void DrawSideView(const RenderClip& c, const RenderOptions& o, double top, double width, Page* pg, double* bottom) {
  std::string& s = pg->s;
  const double x0 = 96, x1 = width - 24;
  const double duration = std::max((c.frames - 1) / c.fps, 1.0 / c.fps);
  const auto X = [&](double time_s) { return x0 + (x1 - x0) * std::clamp(time_s, 0.0, duration) / duration; };
  const auto XF = [&](int f) { return X(f / c.fps); };
  // A run of frames [b, e) spans from half a frame before b to half a frame before e.
  const auto XR = [&](int b, int e) { return std::pair(X((b - 0.5) / c.fps), X((e - 0.5) / c.fps)); };

  s += "<g id=\"sideview\" font-family=\"" + std::string(kFont) + "\">\n";
  pg->Text(x0, top, "Side view over time: heel and toe soles against the terrain under them", 15,
           "font-weight=\"bold\"");
  pg->Text(
      x0, top + 17,
      "sole = joint height - the joint's height above its sole when planted (heel " + Fixed(c.sole_offset_m[0], 3) +
          " / " + Fixed(c.sole_offset_m[2], 3) + " m, toe " + Fixed(c.sole_offset_m[1], 3) + " / " +
          Fixed(c.sole_offset_m[3], 3) + " m, left / right); terrain " +
          (c.terrain_mode == "floor" ? std::string("= flat floor estimate") : "variant " + std::to_string(c.variant)),
      11.5, "fill=\"#555555\"");

  // Height range shared by both feet.
  double lo = INFINITY, hi = -INFINITY;
  for (int f = 0; f < c.frames; ++f) {
    for (int j = 0; j < 4; ++j) {
      const std::size_t i = static_cast<std::size_t>(f) * 4 + static_cast<std::size_t>(j);
      const double sole = c.joints[i].y() - c.sole_offset_m[static_cast<std::size_t>(j)];
      for (double v : {sole, c.feet_terrain_m[i]}) {
        if (!std::isfinite(v)) continue;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
  }
  if (!std::isfinite(lo)) lo = hi = 0.0;
  if (hi - lo < 0.2) hi = lo + 0.2;
  const double pad = 0.06 * (hi - lo);
  lo -= pad;
  hi += pad;
  const double panel_h = 128, gap = 14;
  const double panels_top = top + 30;
  s += "<g id=\"heights\">\n";
  for (int foot = 0; foot < 2; ++foot) {
    const double py = panels_top + foot * (panel_h + gap);
    const auto Y = [&](double h) { return py + panel_h * (hi - h) / (hi - lo); };
    pg->Rect({x0, py, x1 - x0, panel_h}, "fill=\"#fbfbfb\" stroke=\"#888888\" stroke-width=\"0.8\"");
    // Ticks in metres.
    const double step = NiceStep(hi - lo, 4.0);
    const int dec = DecimalsFor(step);
    for (double v = std::ceil(lo / step) * step; v <= hi; v += step) {
      pg->Line(x0, Y(v), x1, Y(v), "stroke=\"#e2e2e2\" stroke-width=\"0.8\"");
      pg->Text(x0 - 6, Y(v) + 4, Num(v, dec), 10.5, "text-anchor=\"end\" fill=\"#444444\"");
    }
    pg->Text(x0 - 52, py + panel_h / 2, foot == 0 ? "left foot" : "right foot", 12,
             "text-anchor=\"middle\" font-weight=\"bold\" fill=\"" +
                 std::string(foot == 0 ? kLeftColour : kRightColour) + "\" transform=\"rotate(-90 " + Num(x0 - 52) +
                 " " + Num(py + panel_h / 2) + ")\"");
    pg->Text(x0 - 38, py + panel_h / 2, "m", 10.5,
             "text-anchor=\"middle\" fill=\"#444444\" transform=\"rotate(-90 " + Num(x0 - 38) + " " +
                 Num(py + panel_h / 2) + ")\"");
    // Terrain under the heel as ground (filled), under the toe as a dashed line; then the soles.
    const int heel = foot * 2, toe = foot * 2 + 1;
    for (int j : {heel, toe}) {
      std::vector<Eigen::Vector2d> terrain(static_cast<std::size_t>(c.frames)), sole(terrain.size());
      for (int f = 0; f < c.frames; ++f) {
        const std::size_t i = static_cast<std::size_t>(f) * 4 + static_cast<std::size_t>(j);
        const double th = std::isfinite(c.feet_terrain_m[i]) ? c.feet_terrain_m[i] : lo;
        terrain[static_cast<std::size_t>(f)] = {XF(f), std::clamp(Y(th), py, py + panel_h)};
        sole[static_cast<std::size_t>(f)] = {
            XF(f), std::clamp(Y(c.joints[i].y() - c.sole_offset_m[static_cast<std::size_t>(j)]), py, py + panel_h)};
      }
      const std::string cls = std::string(kJointClass[static_cast<std::size_t>(j)]);
      if (j == heel) {
        const std::vector<int> kept = DecimatePolyline(terrain, o.tolerance_px);
        s += "<path class=\"ground\" fill=\"#d9c4a3\" fill-opacity=\"0.55\" stroke=\"none\" d=\"M" + Num(x0) + " " +
             Num(py + panel_h);
        for (int k : kept)
          s +=
              "L" + Num(terrain[static_cast<std::size_t>(k)].x()) + " " + Num(terrain[static_cast<std::size_t>(k)].y());
        s += "L" + Num(x1) + " " + Num(py + panel_h) + "Z\"/>\n";
        pg->Polyline(terrain, o.tolerance_px,
                     "class=\"terrain " + cls + "\" fill=\"none\" stroke=\"#7a6548\" stroke-width=\"1.6\"");
      } else {
        pg->Polyline(terrain, o.tolerance_px,
                     "class=\"terrain " + cls +
                         "\" fill=\"none\" stroke=\"#7a6548\" stroke-width=\"1.1\" "
                         "stroke-dasharray=\"5 3\"");
      }
      pg->Polyline(sole, o.tolerance_px,
                   "class=\"sole " + cls + "\" fill=\"none\" stroke=\"" + SideColour(j) + "\" stroke-width=\"" +
                       (j == heel ? "1.7" : "1.3") + "\"" + (j == heel ? "" : " stroke-dasharray=\"4 2.5\"") +
                       " stroke-linejoin=\"round\"");
    }
  }
  s += "</g>\n";

  // Contact bars, one row per joint.
  const double bars_top = panels_top + 2 * (panel_h + gap) + 4;
  const double row_h = 13, row_gap = 4;
  s += "<g id=\"contact-bars\">\n";
  for (int j = 0; j < 4; ++j) {
    const double y = bars_top + j * (row_h + row_gap);
    pg->Rect({x0, y, x1 - x0, row_h}, "fill=\"#f1f1f1\"");
    pg->Text(x0 - 6, y + row_h - 2.5, kJointShort[static_cast<std::size_t>(j)], 11,
             "text-anchor=\"end\" fill=\"" + std::string(SideColour(j)) + "\"");
  }
  for (const ContactRun& run : ContactRuns(c.contacts, c.frames)) {
    const double y = bars_top + run.joint * (row_h + row_gap);
    const auto [a, e] = XR(run.begin, run.end);
    pg->Rect({a, y, std::max(e - a, 0.8), row_h},
             "class=\"contact-bar " + std::string(kJointClass[static_cast<std::size_t>(run.joint)]) + "\" fill=\"" +
                 SideColour(run.joint) + "\"" + (run.joint % 2 ? " fill-opacity=\"0.6\"" : ""));
  }
  s += "</g>\n";

  // Gait bands: runs of the dominant class.
  const double gait_top = bars_top + 4 * (row_h + row_gap) + 4, gait_h = 20;
  s += "<g id=\"gait-bands\">\n";
  pg->Text(x0 - 6, gait_top + 14, "gait", 11.5, "text-anchor=\"end\" font-weight=\"bold\"");
  for (int f = 0; f < c.frames;) {
    const int g = features::DominantGait(std::span<const float>(c.gait).subspan(
        static_cast<std::size_t>(f) * features::kGaitClasses, features::kGaitClasses));
    int e = f + 1;
    while (e < c.frames && features::DominantGait(std::span<const float>(c.gait).subspan(
                               static_cast<std::size_t>(e) * features::kGaitClasses, features::kGaitClasses)) == g) {
      ++e;
    }
    const auto [a, b] = XR(f, e);
    const std::size_t gi = static_cast<std::size_t>(std::clamp(g, 0, 4));
    pg->Rect({a, gait_top, std::max(b - a, 0.8), gait_h},
             "class=\"gait " + std::string(kGaitName[gi]) + "\" fill=\"" + kGaitColour[gi] + "\"");
    if (b - a > 38)
      pg->Text(0.5 * (a + b), gait_top + 14, kGaitName[gi], 11, "text-anchor=\"middle\" fill=\"#333333\"");
    f = e;
  }
  s += "</g>\n";

  // Time axis.
  const double axis_y = gait_top + gait_h + 6;
  {
    const double step = NiceStep(duration, 12.0);
    const int dec = DecimalsFor(step);
    s += "<g id=\"time-axis\">\n";
    pg->Line(x0, axis_y, x1, axis_y, "stroke=\"#444444\"");
    for (double tm = 0.0; tm <= duration + 1e-9; tm += step) {
      pg->Line(X(tm), axis_y, X(tm), axis_y + 5, "stroke=\"#444444\"");
      pg->Text(X(tm), axis_y + 18, Num(tm, dec), 11, "text-anchor=\"middle\"");
    }
    pg->Text(x0 - 6, axis_y + 18, "time (s)", 11.5, "text-anchor=\"end\"");
    s += "</g>\n";
  }

  // Segment boundaries across the whole side view, with the segment's index.
  s += "<g id=\"segments\">\n";
  {
    std::vector<int> bounds;
    for (const RenderClip::Segment& seg : c.segments) {
      bounds.push_back(seg.begin);
      bounds.push_back(seg.end);
    }
    std::sort(bounds.begin(), bounds.end());
    bounds.erase(std::unique(bounds.begin(), bounds.end()), bounds.end());
    for (int f : bounds) {
      const double x = X((f - 0.5) / c.fps);
      pg->Line(x, panels_top, x, gait_top + gait_h,
               "class=\"segment-boundary\" stroke=\"#333333\" stroke-width=\"0.8\" stroke-dasharray=\"3 3\"");
    }
    for (std::size_t k = 0; k < c.segments.size(); ++k) {
      const auto [a, b] = XR(c.segments[k].begin, c.segments[k].end);
      if (b - a < 16) continue;
      pg->Text(0.5 * (a + b), panels_top + 11, "s" + std::to_string(k) + (c.segments[k].flat ? " flat" : ""), 10,
               "text-anchor=\"middle\" fill=\"#333333\"");
    }
  }
  s += "</g>\n";

  // Legend, two rows: lines, then colours.
  double ly = axis_y + 38;
  s += "<g id=\"sideview-legend\">\n";
  double lx = x0;
  const auto item = [&](const std::string& swatch, const std::string& label) {
    s += swatch;
    pg->Text(lx + 30, ly + 4, label, 11.5);
    lx += 30 + 6.6 * static_cast<double>(label.size()) + 22;
  };
  item("<line x1=\"" + Num(lx) + "\" y1=\"" + Num(ly) + "\" x2=\"" + Num(lx + 24) + "\" y2=\"" + Num(ly) +
           "\" stroke=\"" + kLeftColour + "\" stroke-width=\"1.7\"/>",
       "heel sole");
  item("<line x1=\"" + Num(lx) + "\" y1=\"" + Num(ly) + "\" x2=\"" + Num(lx + 24) + "\" y2=\"" + Num(ly) +
           "\" stroke=\"" + kLeftColour + "\" stroke-width=\"1.3\" stroke-dasharray=\"4 2.5\"/>",
       "toe sole");
  item("<rect x=\"" + Num(lx) + "\" y=\"" + Num(ly - 5) +
           "\" width=\"24\" height=\"10\" fill=\"#d9c4a3\" "
           "stroke=\"#7a6548\" stroke-width=\"1.2\"/>",
       "terrain under heel");
  item("<line x1=\"" + Num(lx) + "\" y1=\"" + Num(ly) + "\" x2=\"" + Num(lx + 24) + "\" y2=\"" + Num(ly) +
           "\" stroke=\"#7a6548\" stroke-width=\"1.1\" stroke-dasharray=\"5 3\"/>",
       "terrain under toe");
  item("<line x1=\"" + Num(lx + 12) + "\" y1=\"" + Num(ly - 7) + "\" x2=\"" + Num(lx + 12) + "\" y2=\"" + Num(ly + 7) +
           "\" stroke=\"#333333\" stroke-width=\"0.8\" stroke-dasharray=\"3 3\"/>",
       "terrain segment boundary");
  ly += 20;
  lx = x0;
  for (int j = 0; j < 4; ++j) {
    item("<rect x=\"" + Num(lx + 2) + "\" y=\"" + Num(ly - 6) + "\" width=\"24\" height=\"12\" fill=\"" +
             SideColour(j) + "\"" + (j % 2 ? " fill-opacity=\"0.6\"" : "") + "/>",
         std::string(kJointLabel[static_cast<std::size_t>(j)]) + " contact");
  }
  lx += 12;
  for (int g = 0; g < 5; ++g) {
    item("<rect x=\"" + Num(lx + 4) + "\" y=\"" + Num(ly - 6) + "\" width=\"20\" height=\"12\" fill=\"" +
             kGaitColour[static_cast<std::size_t>(g)] + "\"/>",
         kGaitName[static_cast<std::size_t>(g)]);
  }
  s += "</g>\n";
  s += "</g>\n";
  ly += 16;

  // The segments and what this variant is in each.
  if (!c.segments.empty()) {
    ly += 14;
    s += "<g id=\"segment-list\" font-family=\"" + std::string(kFont) + "\">\n";
    pg->Text(
        x0, ly,
        "Terrain segments (rows), variant " + std::to_string(c.variant) + " of " + std::to_string(c.variants) + ":", 12,
        "font-weight=\"bold\"");
    ly += 16;
    constexpr std::size_t kShown = 16;
    const std::size_t shown = std::min(c.segments.size(), kShown);
    for (std::size_t k = 0; k < shown; ++k) {
      const RenderClip::Segment& seg = c.segments[k];
      pg->Text(x0, ly,
               "s" + std::to_string(k) + "  " + Fixed(seg.begin / c.fps, 2) + " to " + Fixed(seg.end / c.fps, 2) +
                   " s" + (seg.flat ? " (flat)" : "") + ": " + seg.label,
               11);
      ly += 15;
    }
    if (shown < c.segments.size()) {
      pg->Text(x0, ly, "... and " + std::to_string(c.segments.size() - shown) + " more", 11);
      ly += 15;
    }
    s += "</g>\n";
  }
  *bottom = ly;
}

}  // namespace

std::string RenderSvg(const RenderClip& c, const RenderOptions& o) {
  Page pg;
  std::string body;
  const double width = o.width_px;
  // Top-down view box on the left, legends on the right.
  const double right_w = 330;
  const Box td_box{20, 92, width - right_w - 40, std::round((width - right_w - 40) * 0.66)};
  const TopDown td = FitTopDown(c, td_box);
  const double rx = td_box.x + td_box.w + 24;

  // Title.
  pg.s += "<g id=\"title\" font-family=\"" + std::string(kFont) + "\">\n";
  pg.Text(20, 32, c.id, 22, "font-weight=\"bold\"");
  pg.Text(20, 54, "source: " + c.source, 12.5, "fill=\"#333333\"");
  const double duration = (c.frames - 1) / c.fps;
  std::string terrain;
  if (c.terrain_mode == "floor") {
    terrain = "terrain: none yet (flat floor estimate at " + Num(c.floor_m, 3) + " m), variant 0 of 1";
  } else {
    terrain = "terrain: " + c.terrain_mode + ", variant " + std::to_string(c.variant) + " of " +
              std::to_string(c.variants) + " (0-based), " + std::to_string(c.segments.size()) + " segment" +
              (c.segments.size() == 1 ? "" : "s");
  }
  pg.Text(20, 73,
          std::to_string(c.frames) + " frames at " + Num(c.fps, 3) + " fps (" + Num(duration, 2) + " s) · " + terrain,
          12.5, "fill=\"#333333\"");
  pg.s += "</g>\n";

  // Top-down and its legends.
  const Box legend{rx, td_box.y + 8, right_w - 20, 210};
  const double legend_bottom = DrawTopDown(c, o, td, legend, &pg);

  // Marker legend and counts.
  {
    std::string& s = pg.s;
    double y = legend_bottom + 38;
    s += "<g id=\"topdown-legend\" font-family=\"" + std::string(kFont) + "\">\n";
    pg.Text(rx, y, "Top-down view (from above)", 12.5, "font-weight=\"bold\"");
    y += 20;
    const std::vector<ContactRun> runs = ContactRuns(c.contacts, c.frames);
    std::array<int, 4> count{};
    for (const ContactRun& r : runs) ++count[static_cast<std::size_t>(r.joint)];
    for (int j = 0; j < 4; ++j) {
      const double cx = rx + 8, cy = y - 4;
      if (j % 2 == 0) {
        s += "<circle cx=\"" + Num(cx) + "\" cy=\"" + Num(cy) + "\" r=\"4.5\" fill=\"" + SideColour(j) + "\"/>\n";
      } else {
        s += "<path d=\"M" + Num(cx) + " " + Num(cy - 5) + "l5 5l-5 5l-5 -5Z\" fill=\"" + SideColour(j) + "\"/>\n";
      }
      pg.Text(rx + 22, y,
              std::string(kJointLabel[static_cast<std::size_t>(j)]) +
                  " contact: " + std::to_string(count[static_cast<std::size_t>(j)]) + " runs",
              11.5);
      y += 18;
    }
    s += "<line x1=\"" + Num(rx) + "\" y1=\"" + Num(y - 4) + "\" x2=\"" + Num(rx + 16) + "\" y2=\"" + Num(y - 4) +
         "\" stroke=\"#222222\" stroke-width=\"2\"/>\n";
    pg.Text(rx + 22, y, "root trajectory, with its time in s", 11.5);
    y += 18;
    s += "<path d=\"M" + Num(rx) + " " + Num(y - 4) +
         "h16m-5 -3.5l5 3.5l-5 3.5\" stroke=\"#00897b\" "
         "stroke-width=\"1.6\" fill=\"none\"/>\n";
    pg.Text(rx + 22, y, "facing every " + Num(o.facing_interval_s, 2) + " s", 11.5);
    y += 18;
    s += "<circle cx=\"" + Num(rx + 8) + "\" cy=\"" + Num(y - 4) +
         "\" r=\"5\" fill=\"#ffffff\" stroke=\"#2a9d4b\" "
         "stroke-width=\"2.2\"/>\n";
    pg.Text(rx + 22, y, "start", 11.5);
    pg.Rect({rx + 66, y - 8, 9, 9}, "fill=\"#222222\"");
    pg.Text(rx + 82, y, "end", 11.5);
    y += 18;
    pg.Text(rx, y, "markers at the joint's mean position over each run", 10.5, "fill=\"#555555\"");
    y += 26;
    s += "</g>\n";
  }

  double bottom = 0;
  DrawSideView(c, o, td_box.y + td_box.h + 40, width, &pg, &bottom);
  const double height = std::ceil(bottom + 12);

  std::string out;
  out.reserve(pg.s.size() + 512);
  out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + Num(width) + "\" height=\"" +
         Num(height) + "\" viewBox=\"0 0 " + Num(width) + " " + Num(height) + "\" data-frames=\"" +
         std::to_string(c.frames) + "\" data-variant=\"" + std::to_string(c.variant) + "\" data-variants=\"" +
         std::to_string(c.variants) + "\">\n";
  out += "<title>" + EscapeXml(c.id + " (mocapforge render)") + "</title>\n";
  out += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  out += pg.s;
  out += "</svg>\n";
  return out;
}

// ---------------------------------------------------------------------------------------------
// Loading from the work directory

std::vector<std::string> ListClipIds(const std::string& work_dir) {
  namespace fs = std::filesystem;
  std::vector<std::string> ids;
  {
    std::ifstream in(work_dir + "/report.json");
    if (in) {
      std::stringstream buf;
      buf << in.rdbuf();
      const nlohmann::json report = nlohmann::json::parse(buf.str(), nullptr, false);
      if (report.is_object() && report.contains("clips") && report["clips"].is_array()) {
        for (const nlohmann::json& clip : report["clips"]) {
          if (clip.is_object() && clip.contains("id") && clip["id"].is_string() &&
              fs::exists(pipeline::ClipPath(work_dir, clip["id"].get<std::string>()))) {
            ids.push_back(clip["id"].get<std::string>());
          }
        }
      }
    }
  }
  if (ids.empty()) {
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(work_dir + "/clips", ec)) {
      const std::string name = e.path().filename().string();
      if (name.size() <= 3 || name.substr(name.size() - 3) != ".h5") continue;
      const std::string stem = name.substr(0, name.size() - 3);
      bool stage_file = false;
      for (const char* suffix : {".labels", ".features", ".terrain"}) {
        const std::string sfx = suffix;
        if (stem.size() > sfx.size() && stem.compare(stem.size() - sfx.size(), sfx.size(), sfx) == 0) stage_file = true;
      }
      if (!stage_file) ids.push_back(stem);
    }
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

namespace {

std::string JoinIds(const std::vector<std::string>& ids) {
  if (ids.empty()) return "none";
  std::string out;
  const std::size_t shown = std::min<std::size_t>(ids.size(), 20);
  for (std::size_t i = 0; i < shown; ++i) out += (i ? ", " : "") + ids[i];
  if (shown < ids.size()) out += ", ... (" + std::to_string(ids.size()) + " in all)";
  return out;
}

std::string BaseName(const std::string& path) { return std::filesystem::path(path).filename().string(); }

}  // namespace

Status LoadRenderClip(const formats::Config& config, const std::string& id, int variant, RenderClip* out) {
  namespace fs = std::filesystem;
  const std::string& work = config.output.work;
  const std::string clip_path = pipeline::ClipPath(work, id);
  const bool plausible = !id.empty() && id.find('/') == std::string::npos && id != "." && id != "..";
  if (!plausible || !fs::exists(clip_path)) {
    return Status::Error(ErrorKind::kBadInput, clip_path + ": no clip '" + id + "' in the work directory " + work +
                                                   " (clips: " + JoinIds(ListClipIds(work)) +
                                                   "; run mocapforge build first if none)");
  }
  auto clip = std::make_unique<pipeline::CanonicalClip>();
  if (Status s = pipeline::ReadClip(clip_path, clip.get()); !s.ok()) {
    return Status::Error(ErrorKind::kBadInput, s.message().find(clip_path) == std::string::npos
                                                   ? clip_path + ": " + s.message()
                                                   : s.message());
  }
  const int frames = clip->frames();
  if (frames < 1) return Status::Error(ErrorKind::kBadInput, clip_path + ": the clip has no frames");

  const std::string labels_path = pipeline::LabelsPath(work, id);
  if (!fs::exists(labels_path)) {
    return Status::Error(ErrorKind::kBadInput,
                         labels_path + ": no labels for clip '" + id + "' (run mocapforge label CONFIG first)");
  }
  pipeline::ClipLabels labels;
  if (Status s = pipeline::ReadLabels(labels_path, &labels); !s.ok()) {
    return Status::Error(ErrorKind::kBadInput, s.message().find(labels_path) == std::string::npos
                                                   ? labels_path + ": " + s.message()
                                                   : s.message());
  }
  if (labels.frames != frames || labels.contacts.size() != static_cast<std::size_t>(frames) * 4 ||
      labels.gait.size() != static_cast<std::size_t>(frames) * features::kGaitClasses) {
    return Status::Error(ErrorKind::kBadInput, labels_path + ": " + std::to_string(labels.frames) +
                                                   " frames of labels for a clip of " + std::to_string(frames) +
                                                   " frames (stale: run mocapforge label CONFIG)");
  }

  RenderClip& r = *out;
  r = RenderClip{};
  r.id = id;
  r.source = clip->source;
  r.clip_file = clip_path;
  r.fps = clip->fps;
  r.frames = frames;
  features::RootFrames root;
  features::ComputeRootFramesFor(clip->global, clip->profile, clip->fps, 1.0 / 3.0, &root);
  r.root_xz.resize(static_cast<std::size_t>(frames));
  r.facing_xz.resize(static_cast<std::size_t>(frames));
  r.joints.resize(static_cast<std::size_t>(frames) * 4);
  const std::array<int, 4> contact_joints = clip->profile.contact_joints();
  for (int f = 0; f < frames; ++f) {
    const std::size_t u = static_cast<std::size_t>(f);
    r.root_xz[u] = {root.position[u].x(), root.position[u].z()};
    r.facing_xz[u] = root.facing[u];
    for (int j = 0; j < 4; ++j) {
      r.joints[u * 4 + static_cast<std::size_t>(j)] =
          clip->global.position[clip->global.index(f, contact_joints[static_cast<std::size_t>(j)])];
    }
  }
  r.floor_m = features::FlatFloorHeight(clip->global, clip->skeleton, clip->profile);
  r.contacts = std::move(labels.contacts);
  r.gait = std::move(labels.gait);
  {
    std::unique_ptr<formats::H5Reader> reader;
    std::vector<double> clearance;
    std::vector<std::uint64_t> dims;
    if (formats::H5Reader::Open(labels_path, &reader).ok() && reader->Exists("/diagnostics/planted_clearance_m") &&
        reader->ReadFloat64("/diagnostics/planted_clearance_m", &clearance, &dims).ok() && clearance.size() == 4) {
      for (int j = 0; j < 4; ++j) {
        const double v = clearance[static_cast<std::size_t>(j)];
        r.sole_offset_m[static_cast<std::size_t>(j)] = std::isfinite(v) ? v - r.floor_m : 0.0;
      }
    }
  }

  const std::string terrain_path = pipeline::TerrainPath(work, id);
  if (!fs::exists(terrain_path)) {
    if (variant != 0) {
      return Status::Error(ErrorKind::kBadInput, terrain_path + ": no terrain file for clip '" + id +
                                                     "', so only variant 0 (a flat floor "
                                                     "estimate) exists; --variant " +
                                                     std::to_string(variant) + " is out of range");
    }
    r.terrain_mode = "floor";
    r.feet_terrain_m.assign(static_cast<std::size_t>(frames) * 4, r.floor_m);
    return r.Check();
  }
  pipeline::ClipTerrain terrain;
  if (Status s = pipeline::ReadClipTerrain(terrain_path, &terrain); !s.ok()) {
    return Status::Error(ErrorKind::kBadInput, s.message().find(terrain_path) == std::string::npos
                                                   ? terrain_path + ": " + s.message()
                                                   : s.message());
  }
  const int V = std::max(terrain.variants, 1);
  if (variant < 0 || variant >= V) {
    return Status::Error(ErrorKind::kBadInput, terrain_path + ": --variant " + std::to_string(variant) +
                                                   " is out of range: clip '" + id + "' has " + std::to_string(V) +
                                                   " terrain variant" + (V == 1 ? "" : "s") + " (0.." +
                                                   std::to_string(V - 1) + ")");
  }
  const std::size_t F = static_cast<std::size_t>(frames), v = static_cast<std::size_t>(variant);
  if (terrain.frames != frames || terrain.feet_heights.size() != static_cast<std::size_t>(V) * F * 4) {
    return Status::Error(ErrorKind::kBadInput, terrain_path + ": terrain of " + std::to_string(terrain.frames) +
                                                   " frames for a clip of " + std::to_string(frames) +
                                                   " frames (stale: run mocapforge terrain CONFIG)");
  }
  r.terrain_mode = terrain.mode;
  r.terrain_file = terrain_path;
  r.variant = variant;
  r.variants = V;
  r.feet_terrain_m.assign(terrain.feet_heights.begin() + static_cast<std::ptrdiff_t>(v * F * 4),
                          terrain.feet_heights.begin() + static_cast<std::ptrdiff_t>((v + 1) * F * 4));
  const std::size_t cells = static_cast<std::size_t>(std::max(terrain.map_width, 0)) *
                            static_cast<std::size_t>(std::max(terrain.map_depth, 0));
  if (cells > 0 && terrain.map_heights.size() == static_cast<std::size_t>(V) * cells && terrain.map_cell_m > 0.0) {
    r.map_width = terrain.map_width;
    r.map_depth = terrain.map_depth;
    r.map_origin_x = terrain.map_origin_x;
    r.map_origin_z = terrain.map_origin_z;
    r.map_cell_m = terrain.map_cell_m;
    r.map_heights.assign(terrain.map_heights.begin() + static_cast<std::ptrdiff_t>(v * cells),
                         terrain.map_heights.begin() + static_cast<std::ptrdiff_t>((v + 1) * cells));
  }
  // Without a map (flat mode), the plane is the terrain under the feet.
  double sum = 0.0;
  int n = 0;
  for (double h : r.feet_terrain_m) {
    if (std::isfinite(h)) {
      sum += h;
      ++n;
    }
  }
  if (n > 0) r.floor_m = sum / n;
  for (std::size_t k = 0; k < terrain.segments.size(); ++k) {
    const pipeline::ClipTerrain::Segment& seg = terrain.segments[k];
    RenderClip::Segment out_seg;
    out_seg.begin = std::clamp(seg.row_begin, 0, frames);
    out_seg.end = std::clamp(seg.row_end, out_seg.begin, frames);
    out_seg.flat = seg.flat;
    const int sv = std::min(variant, std::max(seg.variants, 1) - 1);
    std::string label;
    if (k < terrain.variant_info.size() && static_cast<std::size_t>(sv) < terrain.variant_info[k].size()) {
      const pipeline::ClipTerrain::VariantInfo& info = terrain.variant_info[k][static_cast<std::size_t>(sv)];
      if (info.source < 0) {
        label = "plane at " + Num(info.offset_y, 3) + " m";
      } else {
        const std::string name = static_cast<std::size_t>(info.source) < terrain.source_names.size()
                                     ? BaseName(terrain.source_names[static_cast<std::size_t>(info.source)])
                                     : "source " + std::to_string(info.source);
        label = name + " at x " + Num(info.x, 2) + ", z " + Num(info.z, 2) + " m, yaw " +
                Num(info.yaw * 180.0 / 3.14159265358979323846, 0) + "\u00b0, height offset " + Num(info.offset_y, 3) +
                " m, score " + Num(std::sqrt(std::max(info.score, 0.0)) * 1000.0, 1) + " mm rms";
      }
      label += "; contact error after correction " + Num(info.contact_error_m * 1000.0, 1) +
               " mm, deepest free foot below it " + Num(info.penetration_m * 1000.0, 1) + " mm";
    } else {
      label = seg.flat ? "flat" : "fitted";
    }
    if (sv != variant) label += " (has " + std::to_string(seg.variants) + ", shows its last)";
    out_seg.label = label;
    r.segments.push_back(std::move(out_seg));
  }
  return r.Check();
}

}  // namespace mocapforge::inspect
