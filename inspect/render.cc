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
#include "inspect/render_svg.h"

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

std::string RenderSvg(const RenderClip& c, const RenderOptions& o) {
  using namespace svg;  // NOLINT(google-build-using-namespace): the page builder's vocabulary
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

}  // namespace mocapforge::inspect
