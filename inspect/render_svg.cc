// SVG helpers of the render (inspect/render_svg.h). Every number is written with std::to_chars
// (locale-independent).
#include "inspect/render_svg.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace mocapforge::inspect::svg {

const char* SideColour(int joint) { return joint < 2 ? kLeftColour : kRightColour; }

// Shortest fixed text with at most `decimals` decimals ("12.5", "3", "-0.25"); never "-0".
std::string Num(double v, int decimals) {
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

}  // namespace mocapforge::inspect::svg
