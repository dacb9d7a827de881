#include "inspect/inspect.h"

#include <cstdio>

#include <nlohmann/json.hpp>

namespace mocapforge::inspect {
namespace {

// printf-style formatting of a few doubles; the format is always a literal at the call site.

#define MF_FORMAT(...)                                \
  ([&] {                                              \
    char buf_[160];                                   \
    std::snprintf(buf_, sizeof buf_, __VA_ARGS__);    \
    return std::string(buf_);                         \
  }())

nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

ClipSummary Summarize(const pipeline::RawClip& clip, const features::Profile* profile) {
  ClipSummary s;
  const features::Skeleton& sk = clip.skeleton;
  s.path = clip.path;
  s.joints = sk.joint_count();
  for (int j = 0; j < sk.joint_count(); ++j) {
    if (sk.parents[static_cast<std::size_t>(j)] < 0) ++s.roots;
    if (sk.has_end_site[static_cast<std::size_t>(j)]) ++s.end_sites;
    const features::JointChannels& ch = sk.channels[static_cast<std::size_t>(j)];
    for (std::uint8_t c = 0; c < ch.count; ++c) {
      if (formats::IsPosition(ch.order[c])) {
        ++s.joints_with_position_channels;
        break;
      }
    }
  }
  s.channels = sk.channel_count;
  s.frames = clip.file.frame_count;
  s.frame_time_s = clip.file.frame_time_s;
  s.fps = clip.file.fps();
  s.duration_s = static_cast<double>(s.frames) * s.frame_time_s;
  if (!clip.global.position.empty()) {
    s.bbox_min = s.bbox_max = clip.global.position.front();
    for (const Eigen::Vector3d& p : clip.global.position) {
      s.bbox_min = s.bbox_min.cwiseMin(p);
      s.bbox_max = s.bbox_max.cwiseMax(p);
    }
  }
  s.height = features::MeasureStandingHeight(sk, clip.global, -1, profile);
  s.units = features::GuessUnits(s.height.height);
  return s;
}

std::string SummaryToJson(const ClipSummary& s, const features::Skeleton& sk,
                          const std::string& profile_toml) {
  nlohmann::json skeleton = nlohmann::json::array();
  for (int j = 0; j < sk.joint_count(); ++j) {
    const std::size_t u = static_cast<std::size_t>(j);
    nlohmann::json channels = nlohmann::json::array();
    for (std::uint8_t c = 0; c < sk.channels[u].count; ++c) {
      channels.push_back(formats::ChannelName(sk.channels[u].order[c]));
    }
    skeleton.push_back({{"name", sk.names[u]},
                        {"parent", sk.parents[u]},
                        {"offset", Vec(sk.offsets[u])},
                        {"channels", channels},
                        {"end_site", sk.has_end_site[u] ? Vec(sk.end_sites[u]) : nlohmann::json()}});
  }
  nlohmann::json j = {
      {"format", "mocapforge-inspect"},
      {"format_version", 1},
      {"path", s.path},
      {"joints", s.joints},
      {"roots", s.roots},
      {"end_sites", s.end_sites},
      {"channels", s.channels},
      {"joints_with_position_channels", s.joints_with_position_channels},
      {"frames", s.frames},
      {"frame_time_s", s.frame_time_s},
      {"fps", s.fps},
      {"duration_s", s.duration_s},
      {"bbox", {{"min", Vec(s.bbox_min)}, {"max", Vec(s.bbox_max)}}},
      {"standing_height",
       {{"value", s.height.height},
        {"up_axis", s.height.up_axis == 2 ? "z" : "y"},
        {"up_axis_guessed", s.height.up_axis_guessed},
        {"method", s.height.from_profile ? "profile" : "extent"}}},
      {"units",
       {{"guess", s.units.unit.name},
        {"metres_per_unit", s.units.unit.metres},
        {"height_m", s.units.height_m},
        {"plausible", s.units.plausible}}},
      {"skeleton", skeleton},
  };
  if (!profile_toml.empty()) j["profile"] = profile_toml;
  return j.dump(2) + "\n";
}

std::string SummaryToText(const ClipSummary& s, const features::Skeleton& sk) {
  std::string out = s.path + "\n\nskeleton:\n";
  std::vector<int> depth(static_cast<std::size_t>(sk.joint_count()), 0);
  for (int j = 0; j < sk.joint_count(); ++j) {
    const std::size_t u = static_cast<std::size_t>(j);
    const int parent = sk.parents[u];
    depth[u] = parent < 0 ? 0 : depth[static_cast<std::size_t>(parent)] + 1;
    out.append(2 + 2 * static_cast<std::size_t>(depth[u]), ' ');
    out += sk.names[u];
    out += "  [";
    for (std::uint8_t c = 0; c < sk.channels[u].count; ++c) {
      if (c) out += ' ';
      out += formats::ChannelName(sk.channels[u].order[c]);
    }
    out += "]\n";
  }
  const char* up = s.height.up_axis == 2 ? "z" : "y";
  out += "\njoints:          " + std::to_string(s.joints) + " (" + std::to_string(s.roots) +
         (s.roots == 1 ? " root, " : " roots, ") + std::to_string(s.end_sites) + " end sites)\n";
  out += "channels:        " + std::to_string(s.channels) + " per frame (" +
         std::to_string(s.joints_with_position_channels) + " joints with position channels)\n";
  out += "frames:          " + std::to_string(s.frames) + "\n";
  out += "frame rate:      " + MF_FORMAT("%.4g fps (frame time %.7g s)", s.fps, s.frame_time_s) + "\n";
  out += "duration:        " + MF_FORMAT("%.3f s", s.duration_s) + "\n";
  out += "bounding box:    " + MF_FORMAT("min (%.3f, %.3f, %.3f)", s.bbox_min.x(), s.bbox_min.y(), s.bbox_min.z()) +
         MF_FORMAT(" max (%.3f, %.3f, %.3f) file units", s.bbox_max.x(), s.bbox_max.y(), s.bbox_max.z()) + "\n";
  out += "standing height: " + MF_FORMAT("%.4g file units along ", s.height.height) + up +
         (s.height.up_axis_guessed ? " (up axis guessed)" : "") +
         (s.height.from_profile ? ", upright from the profile's bones" : ", median body extent") + "\n";
  out += "units guess:     " + std::string(s.units.unit.name) +
         MF_FORMAT(" (%.6g m per unit, height %.2f m)", s.units.unit.metres, s.units.height_m) +
         (s.units.plausible ? "" : " -- implausible height, set input.scale by hand") + "\n";
  return out;
}

}  // namespace mocapforge::inspect
