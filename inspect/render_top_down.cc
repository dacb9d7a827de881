// The render's top-down view (docs/render.md): terrain height map, grid, root trajectory with
// time marks, facing arrows, footstep contacts, scale bar, axes and the height legend.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "inspect/render_svg.h"

namespace mocapforge::inspect::svg {
namespace {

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

// The height range of the colour ramp over the view's map cells (or the floor).
HeightRange RangeOf(const RenderClip& c, const ViewMap& vm) {
  HeightRange range;
  if (vm.any) {
    range.lo = vm.lo;
    range.hi = vm.hi;
  } else {
    range.lo = range.hi = c.floor_m;
  }
  range.flat = !(range.hi - range.lo >= 0.02);
  return range;
}

// Terrain: one rect per horizontal run of cells of one colour level. Returns how many rects.
int DrawMap(const RenderClip& c, const TopDown& t, const ViewMap& vm, const HeightRange& range, int levels, Page* pg) {
  std::string& s = pg->s;
  const Box& b = t.box;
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
  return map_rects;
}

// Grid every metre (or coarser), light, under the trajectory.
void DrawGrid(const TopDown& t, Page* pg) {
  std::string& s = pg->s;
  const Box& b = t.box;
  const double step = NiceStep(std::max(t.x1() - t.x0, t.z1() - t.z0), 8.0) >= 1.0
                          ? NiceStep(std::max(t.x1() - t.x0, t.z1() - t.z0), 8.0)
                          : 1.0;
  s += "<g id=\"grid\" stroke=\"#ffffff\" stroke-opacity=\"0.55\" stroke-width=\"0.8\">\n";
  for (double x = std::ceil(t.x0 / step) * step; x <= t.x1(); x += step) pg->Line(t.X(x), b.y, t.X(x), b.y + b.h, "");
  for (double z = std::ceil(t.z0 / step) * step; z <= t.z1(); z += step) pg->Line(b.x, t.Y(z), b.x + b.w, t.Y(z), "");
  s += "</g>\n";
}

// Trajectory, with a dot and the time every few seconds. Returns the trajectory in page pixels.
std::vector<Eigen::Vector2d> DrawTrajectory(const RenderClip& c, const RenderOptions& o, const TopDown& t, Page* pg) {
  std::string& s = pg->s;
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
  return px;
}

// Facing arrows: a fixed length on the page, so they read at any scale.
void DrawFacing(const RenderClip& c, const RenderOptions& o, const std::vector<Eigen::Vector2d>& px, Page* pg) {
  std::string& s = pg->s;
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
}

// Start and end.
void DrawStartAndEnd(const std::vector<Eigen::Vector2d>& px, Page* pg) {
  std::string& s = pg->s;
  if (!px.empty()) {
    s += "<circle id=\"start\" cx=\"" + Num(px.front().x()) + "\" cy=\"" + Num(px.front().y()) +
         "\" r=\"6\" fill=\"#ffffff\" stroke=\"#2a9d4b\" stroke-width=\"2.5\"/>\n";
    pg->Rect({px.back().x() - 5, px.back().y() - 5, 10, 10}, "id=\"end\" fill=\"#222222\"");
  }
}

// Footstep contacts: one marker per contact run at the joint's mean position over the run.
void DrawContacts(const RenderClip& c, const TopDown& t, Page* pg) {
  std::string& s = pg->s;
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
}

// Scale bar: bottom left, a nice length of about a fifth of the view.
void DrawScaleBar(const TopDown& t, Page* pg) {
  std::string& s = pg->s;
  const Box& b = t.box;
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
void DrawAxes(const Box& b, Page* pg) {
  std::string& s = pg->s;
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

// Height legend: the quantised ramp with ticks in metres. Returns its bottom.
double DrawHeightLegend(const RenderClip& c, const ViewMap& vm, const HeightRange& range, int levels, const Box& legend,
                        Page* pg) {
  std::string& s = pg->s;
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
  return legend_bottom;
}

}  // namespace

// The view, its parts in drawing order, then the height legend (whose bottom it returns).
double DrawTopDown(const RenderClip& c, const RenderOptions& o, const TopDown& t, const Box& legend, Page* pg) {
  std::string& s = pg->s;
  const Box& b = t.box;
  s += "<g id=\"topdown\">\n";
  s += "<clipPath id=\"topdown-clip\"><rect x=\"" + Num(b.x) + "\" y=\"" + Num(b.y) + "\" width=\"" + Num(b.w) +
       "\" height=\"" + Num(b.h) + "\"/></clipPath>\n";
  pg->Rect(b, "fill=\"#eeeeee\"");
  const ViewMap vm = ViewOfMap(c, t, o.max_map_cells);
  const HeightRange range = RangeOf(c, vm);
  const int levels = o.height_levels;
  const int map_rects = DrawMap(c, t, vm, range, levels, pg);
  DrawGrid(t, pg);
  const std::vector<Eigen::Vector2d> px = DrawTrajectory(c, o, t, pg);
  DrawFacing(c, o, px, pg);
  DrawStartAndEnd(px, pg);
  DrawContacts(c, t, pg);
  pg->Rect(b, "fill=\"none\" stroke=\"#555555\" stroke-width=\"1\"");
  DrawScaleBar(t, pg);
  DrawAxes(b, pg);
  s += "</g>\n";
  const double legend_bottom = DrawHeightLegend(c, vm, range, levels, legend, pg);
  s += "<!-- terrain map: " + std::to_string(map_rects) + " rects -->\n";
  return legend_bottom;
}

}  // namespace mocapforge::inspect::svg
