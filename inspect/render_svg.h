// Internal to inspect/render*.cc (docs/render.md): the SVG page builder, number formatting,
// colours and the top-down view's world-to-page mapping that the render's views share, and the
// two views. World metres and seconds in, SVG pixels out; pure functions on caller-owned data.
#pragma once

#include <Eigen/Core>
#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "inspect/render.h"

namespace mocapforge::inspect::svg {

constexpr std::array<const char*, 4> kJointLabel = {"left heel", "left toe", "right heel", "right toe"};
constexpr std::array<const char*, 4> kJointShort = {"L heel", "L toe", "R heel", "R toe"};
constexpr std::array<const char*, 4> kJointClass = {"left heel", "left toe", "right heel", "right toe"};
constexpr const char* kLeftColour = "#1f5fae";
constexpr const char* kRightColour = "#d1495b";
constexpr std::array<const char*, 5> kGaitName = {"stand", "walk", "jog", "jump", "crouch"};
constexpr std::array<const char*, 5> kGaitColour = {"#bdbdbd", "#8cc084", "#f5a65b", "#b48ecf", "#c9a27e"};
constexpr const char* kFont = "DejaVu Sans, Liberation Sans, Arial, Helvetica, sans-serif";

const char* SideColour(int joint);

// Shortest fixed text with at most `decimals` decimals ("12.5", "3", "-0.25"); never "-0".
std::string Num(double v, int decimals = 1);

// Fixed text with exactly `decimals` decimals.
std::string Fixed(double v, int decimals);

// A "nice" tick step (1, 2, 2.5 or 5 times a power of ten) giving about `target` ticks.
double NiceStep(double range, double target);

// Decimals that show `step` exactly (at most 4).
int DecimalsFor(double step);

// The height ramp: pale green low, through sand, to brown high. t in [0, 1].
std::string RampColour(double t);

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

TopDown FitTopDown(const RenderClip& c, const Box& box);

// The top-down view in t.box and its height legend in `legend`; returns the legend's bottom.
double DrawTopDown(const RenderClip& c, const RenderOptions& o, const TopDown& t, const Box& legend, Page* pg);

// The side view over time from `top` down, `width` wide; *bottom gets its bottom.
void DrawSideView(const RenderClip& c, const RenderOptions& o, double top, double width, Page* pg, double* bottom);

}  // namespace mocapforge::inspect::svg
