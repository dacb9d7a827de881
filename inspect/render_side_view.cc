// The render's side view over time (docs/render.md): heel and toe soles against the terrain
// under them per foot, contact bars, gait bands, the time axis, terrain segments and the legend.
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "features/gait.h"
#include "inspect/render_svg.h"

namespace mocapforge::inspect::svg {

namespace {

// Where the side view's parts go on the page, and time to page x.
struct SideLayout {
  double x0 = 96, x1 = 0;           // the time axis' page x range
  double duration = 0, fps = 0;     // s, frames per s
  double lo = 0, hi = 0;            // the height panels' range (m)
  double panels_top = 0, panel_h = 128, gap = 14;
  double bars_top = 0, row_h = 13, row_gap = 4;
  double gait_top = 0, gait_h = 20;
  double axis_y = 0;
  double X(double time_s) const { return x0 + (x1 - x0) * std::clamp(time_s, 0.0, duration) / duration; }
  double XF(int f) const { return X(f / fps); }
  // A run of frames [b, e) spans from half a frame before b to half a frame before e.
  std::pair<double, double> XR(int b, int e) const { return std::pair(X((b - 0.5) / fps), X((e - 0.5) / fps)); }
};

// The title lines.
void DrawSideTitle(const RenderClip& c, const SideLayout& sv, double top, Page* pg) {
  std::string& s = pg->s;
  const double x0 = sv.x0;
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
}

// Height range shared by both feet: the soles and the terrain under them, padded.
void SoleRange(const RenderClip& c, SideLayout* sv) {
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
  sv->lo = lo - pad;
  sv->hi = hi + pad;
}

// One foot's panel: terrain under the heel as ground (filled), under the toe as a dashed line;
// then the soles.
void DrawFootPanel(const RenderClip& c, const RenderOptions& o, const SideLayout& sv, int foot, Page* pg) {
  std::string& s = pg->s;
  const double x0 = sv.x0, x1 = sv.x1;
  const double lo = sv.lo, hi = sv.hi, panel_h = sv.panel_h, panels_top = sv.panels_top, gap = sv.gap;
  const auto XF = [&](int f) { return sv.XF(f); };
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

// Contact bars, one row per joint.
void DrawContactBars(const RenderClip& c, const SideLayout& sv, Page* pg) {
  std::string& s = pg->s;
  const double x0 = sv.x0, x1 = sv.x1;
  const auto XR = [&](int b, int e) { return sv.XR(b, e); };
  const double bars_top = sv.bars_top, row_h = sv.row_h, row_gap = sv.row_gap;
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
}

// Gait bands: runs of the dominant class.
void DrawGaitBands(const RenderClip& c, const SideLayout& sv, Page* pg) {
  std::string& s = pg->s;
  const double x0 = sv.x0;
  const auto XR = [&](int b, int e) { return sv.XR(b, e); };
  const double gait_top = sv.gait_top, gait_h = sv.gait_h;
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
}

// Time axis.
void DrawTimeAxis(const SideLayout& sv, Page* pg) {
  std::string& s = pg->s;
  const double x0 = sv.x0, x1 = sv.x1;
  const auto X = [&](double time_s) { return sv.X(time_s); };
  const double duration = sv.duration, axis_y = sv.axis_y;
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
void DrawSegmentBoundaries(const RenderClip& c, const SideLayout& sv, Page* pg) {
  std::string& s = pg->s;
  const auto X = [&](double time_s) { return sv.X(time_s); };
  const auto XR = [&](int b, int e) { return sv.XR(b, e); };
  const double panels_top = sv.panels_top, gait_top = sv.gait_top, gait_h = sv.gait_h;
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
}

// Legend, two rows: lines, then colours. Returns the y below it.
double DrawSideLegend(const SideLayout& sv, Page* pg) {
  std::string& s = pg->s;
  const double x0 = sv.x0;
  double ly = sv.axis_y + 38;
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
  s += "</g>\n";  // the side view's group, which DrawSideTitle opened
  return ly + 16;
}

// The segments and what this variant is in each. Returns the y below the list.
double DrawSegmentList(const RenderClip& c, const SideLayout& sv, double ly, Page* pg) {
  std::string& s = pg->s;
  const double x0 = sv.x0;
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
  return ly;
}

}  // namespace

// Side view: time on x; heights, contact bars, gait bands, segments.
void DrawSideView(const RenderClip& c, const RenderOptions& o, double top, double width, Page* pg, double* bottom) {
  SideLayout sv;
  sv.x1 = width - 24;
  sv.fps = c.fps;
  sv.duration = std::max((c.frames - 1) / c.fps, 1.0 / c.fps);
  DrawSideTitle(c, sv, top, pg);
  SoleRange(c, &sv);
  sv.panels_top = top + 30;
  pg->s += "<g id=\"heights\">\n";
  for (int foot = 0; foot < 2; ++foot) DrawFootPanel(c, o, sv, foot, pg);
  pg->s += "</g>\n";
  sv.bars_top = sv.panels_top + 2 * (sv.panel_h + sv.gap) + 4;
  DrawContactBars(c, sv, pg);
  sv.gait_top = sv.bars_top + 4 * (sv.row_h + sv.row_gap) + 4;
  DrawGaitBands(c, sv, pg);
  sv.axis_y = sv.gait_top + sv.gait_h + 6;
  DrawTimeAxis(sv, pg);
  DrawSegmentBoundaries(c, sv, pg);
  *bottom = DrawSegmentList(c, sv, DrawSideLegend(sv, pg), pg);
}

}  // namespace mocapforge::inspect::svg
