// The table and the JSON of `mocapforge eval` (inspect/eval.h; fields in docs/eval.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "inspect/eval.h"

namespace mocapforge::inspect {
namespace {

constexpr const char* kJointNames[] = {"left_heel", "left_toe", "right_heel", "right_toe"};
constexpr const char* kGaitNames[] = {"stand", "walk", "jog", "jump", "crouch"};

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json ColumnJson(const EvalColumn& c) {
  const EvalFigures& f = c.figures;
  nlohmann::json duty = nlohmann::json::object();
  for (int k = 0; k < 4; ++k) duty[kJointNames[k]] = Number(f.duty_factor[static_cast<std::size_t>(k)]);
  duty["left_foot"] = Number(f.foot_duty_factor[0]);
  duty["right_foot"] = Number(f.foot_duty_factor[1]);
  nlohmann::json gait = nlohmann::json::object();
  for (int k = 0; k < 5; ++k) gait[kGaitNames[k]] = Number(f.gait_share[static_cast<std::size_t>(k)]);
  return {{"name", c.name},
          {"path", c.path},
          {"clips", f.clips},
          {"frames", f.frames},
          {"seconds", f.seconds},
          {"rotation_joints", c.rotation_joints},
          {"joint_angle_update_dps", Number(f.joint_angle_update_dps)},
          {"foot_skating_mps", Number(f.foot_skating_mps)},
          {"contact_samples", f.contact_samples},
          {"penetration",
           {{"ground", c.ground},
            {"mean_m", Number(f.penetration_mean_m)},
            {"max_m", Number(f.penetration_max_m)},
            {"share_below", Number(f.penetration_share)},
            {"off_terrain_samples", f.off_terrain_samples}}},
          {"duty_factor", duty},
          {"gait_share", gait}};
}

// `v` with `digits` decimals, "-" when undefined.
std::string Format(int digits, double v) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

struct Row {
  std::string label;
  std::function<std::string(const EvalColumn&)> cell;
};

std::vector<Row> Rows() {
  auto fig = [](int digits, double EvalFigures::*member) {
    return [digits, member](const EvalColumn& c) { return Format(digits, c.figures.*member); };
  };
  auto count = [](long EvalFigures::*member) {
    return [member](const EvalColumn& c) { return std::to_string(c.figures.*member); };
  };
  std::vector<Row> rows = {
      {"clips", [](const EvalColumn& c) { return std::to_string(c.figures.clips); }},
      {"frames", count(&EvalFigures::frames)},
      {"seconds", fig(2, &EvalFigures::seconds)},
      {"rotation joints", [](const EvalColumn& c) { return std::to_string(c.rotation_joints); }},
      {"joint angle update (deg/s)", fig(3, &EvalFigures::joint_angle_update_dps)},
      {"foot skating (m/s)", fig(4, &EvalFigures::foot_skating_mps)},
      {"contact samples", count(&EvalFigures::contact_samples)},
      {"penetration mean (m)", fig(5, &EvalFigures::penetration_mean_m)},
      {"penetration max (m)", fig(4, &EvalFigures::penetration_max_m)},
      {"below ground (share)", fig(4, &EvalFigures::penetration_share)},
  };
  for (int k = 0; k < 4; ++k) {
    rows.push_back({std::string("duty ") + kJointNames[k], [k](const EvalColumn& c) {
                      return Format(3, c.figures.duty_factor[static_cast<std::size_t>(k)]);
                    }});
  }
  for (int k = 0; k < 2; ++k) {
    rows.push_back({k == 0 ? "duty left_foot" : "duty right_foot", [k](const EvalColumn& c) {
                      return Format(3, c.figures.foot_duty_factor[static_cast<std::size_t>(k)]);
                    }});
  }
  for (int k = 0; k < 5; ++k) {
    rows.push_back({std::string("gait ") + kGaitNames[k], [k](const EvalColumn& c) {
                      return Format(3, c.figures.gait_share[static_cast<std::size_t>(k)]);
                    }});
  }
  return rows;
}

void Pad(std::string* line, std::size_t width) {
  if (line->size() < width) line->append(width - line->size(), ' ');
}

}  // namespace

nlohmann::json EvalJson(const EvalReport& report) {
  nlohmann::json motion = nlohmann::json::array();
  for (const EvalColumn& c : report.motion) motion.push_back(ColumnJson(c));
  return {{"fps", report.fps},
          {"reference_kind", report.reference_kind},
          {"motion", motion},
          {"reference", report.reference ? ColumnJson(*report.reference) : nlohmann::json(nullptr)},
          {"warnings", report.warnings}};
}

std::string EvalTable(const EvalReport& report) {
  std::vector<const EvalColumn*> columns;
  for (const EvalColumn& c : report.motion) columns.push_back(&c);
  if (report.reference) columns.push_back(&*report.reference);
  const std::vector<Row> rows = Rows();
  std::size_t label_width = 0;
  for (const Row& r : rows) label_width = std::max(label_width, r.label.size());
  label_width += 2;
  std::vector<std::size_t> widths;
  for (const EvalColumn* c : columns) widths.push_back(std::max<std::size_t>(c->name.size(), 10) + 2);
  std::string out = "eval at " + Format(report.fps == std::floor(report.fps) ? 0 : 3, report.fps) + " fps (docs/eval.md)\n";
  auto line = [&](const std::string& label, const std::function<std::string(const EvalColumn&)>& cell) {
    std::string text = label;
    Pad(&text, label_width);
    std::size_t end = label_width;
    for (std::size_t i = 0; i < columns.size(); ++i) {
      text += cell(*columns[i]);
      end += widths[i];
      Pad(&text, end);
    }
    while (!text.empty() && text.back() == ' ') text.pop_back();
    out += text + "\n";
  };
  line("", [](const EvalColumn& c) { return c.name; });
  for (const Row& r : rows) line(r.label, r.cell);
  for (const EvalColumn* c : columns) out += "ground of " + c->name + ": " + c->ground + "\n";
  return out;
}

}  // namespace mocapforge::inspect
