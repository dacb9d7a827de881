// The effective config written as TOML (config.h: ToToml) and the enum spellings.
#include <string>

#include "formats/config.h"
#include "formats/config_schema.h"
#include "formats/toml_text.h"

namespace mocapforge::formats {
namespace {

using config_schema::NameOf;

class TomlWriter {
 public:
  void Header(std::string_view name) {
    if (!text_.empty()) text_ += '\n';
    text_ += '[';
    text_.append(name);
    text_ += "]\n";
  }
  void Line(std::string_view key, const std::string& value, std::string_view comment = {}) {
    std::string line = TomlKey(key);
    line += " = ";
    line += value;
    if (!comment.empty()) {
      if (line.size() < kCommentColumn) line.resize(kCommentColumn, ' ');
      else line += "  ";
      line += "# ";
      line.append(comment);
    }
    text_ += line;
    text_ += '\n';
  }
  void Comment(std::string_view comment) {
    text_ += "# ";
    text_.append(comment);
    text_ += '\n';
  }
  std::string& text() { return text_; }

 private:
  static constexpr std::size_t kCommentColumn = 34;
  std::string text_;
};

std::string StringArray(const std::vector<std::string>& list) {
  std::string text = "[";
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (i > 0) text += ", ";
    text += TomlString(list[i]);
  }
  return text + "]";
}

std::string Bool(bool b) { return b ? "true" : "false"; }

}  // namespace

std::string_view ToString(UpAxis v) { return NameOf(config_schema::kUpAxes, v); }
std::string_view ToString(GaitClass v) { return NameOf(config_schema::kGaits, v); }
std::string_view ToString(TerrainMode v) { return NameOf(config_schema::kTerrainModes, v); }
std::string_view ToString(Layout v) { return NameOf(config_schema::kLayouts, v); }
std::string_view ToString(RotationEncoding v) { return NameOf(config_schema::kRotations, v); }
std::string_view ToString(PastFrame v) { return NameOf(config_schema::kPastFrames, v); }
std::string_view ToString(StdMode v) { return NameOf(config_schema::kStdModes, v); }

std::string ToToml(const Config& c) {
  TomlWriter w;
  w.Comment("mocapforge effective config: every key with the value used (docs/config.md).");
  if (!c.config_dir.empty()) {
    w.Comment("Paths are resolved against the config directory " + TomlString(c.config_dir) + ".");
  }

  const InputConfig& in = c.input;
  w.Header("input");
  w.Line("files", StringArray(in.files), "globs of BVH files");
  w.Line("profile", TomlString(in.profile), "\"auto\" or a profile TOML");
  w.Line("scale", in.scale ? TomlFloat(*in.scale) : "\"auto\"", "file units -> metres, or \"auto\"");
  w.Line("up", TomlString(ToString(in.up)), "file's up axis: \"y\" or \"z\"");
  w.Line("fps", TomlFloat(in.fps), "canonical frame rate, frames/s");
  w.Line("mirror", Bool(in.mirror), "also emit mirrored clips");

  const LabelsConfig& lb = c.labels;
  w.Header("labels");
  w.Line("contact_velocity", TomlFloat(lb.contact_velocity_mps), "m/s");
  w.Line("contact_height", TomlFloat(lb.contact_height_m), "m");
  if (lb.contact_velocity_toe_mps) {
    w.Line("contact_velocity_toe", TomlFloat(*lb.contact_velocity_toe_mps), "m/s");
  } else {
    w.Comment("contact_velocity_toe unset: the toes use contact_velocity (m/s)");
  }
  if (lb.contact_height_toe_m) {
    w.Line("contact_height_toe", TomlFloat(*lb.contact_height_toe_m), "m");
  } else {
    w.Comment("contact_height_toe unset: the toes use contact_height (m)");
  }
  w.Line("hysteresis", TomlFloat(lb.hysteresis), "release at threshold x hysteresis");
  w.Line("min_contact_s", TomlFloat(lb.min_contact_s), "s");
  w.Line("min_gap_s", TomlFloat(lb.min_gap_s), "s");
  w.Line("gait", TomlString(lb.gait ? ToString(*lb.gait) : "auto"), "\"auto\" or a gait label");
  if (lb.gait_overrides.empty()) {
    w.Line("gait_overrides", "{}", "glob -> gait label");
  } else {
    w.Header("labels.gait_overrides");
    for (const GaitOverride& o : lb.gait_overrides) w.Line(o.pattern, TomlString(ToString(o.gait)));
  }

  const TerrainConfig& tr = c.terrain;
  w.Header("terrain");
  w.Line("mode", TomlString(ToString(tr.mode)), "\"flat\" or \"fit\"");
  w.Line("sources", StringArray(tr.sources), "heightmaps / meshes; empty: generated");
  w.Line("variants", std::to_string(tr.variants), "best patches kept per segment");
  w.Line("patch_count", std::to_string(tr.patch_count), "patches sampled from the sources");
  w.Line("patch_size_m", TomlFloat(tr.patch_size_m), "m");
  w.Line("seed", std::to_string(tr.seed));
  w.Line("flat_threshold_m", TomlFloat(tr.flat_threshold_m), "m");
  w.Line("cell_m", TomlFloat(tr.cell_m), "m between heightmap samples");
  w.Line("height_scale", TomlFloat(tr.height_scale), "m per stored unit");
  w.Line("generated", std::to_string(tr.generated), "procedural maps when sources is empty");

  const FeaturesConfig& ft = c.features;
  w.Header("features");
  w.Line("layout", TomlString(ToString(ft.layout)), "\"mcst\" or \"pfnn\"");
  std::string frames = "[";
  for (std::size_t i = 0; i < ft.past_frames.size(); ++i) {
    if (i > 0) frames += ", ";
    frames += std::to_string(ft.past_frames[i]);
  }
  w.Line("past_frames", frames + "]", "frames at the canonical rate");
  w.Line("rotation", TomlString(ToString(ft.rotation)), "\"log\", \"quat\" or \"6d\"");
  w.Line("past_relative_to", TomlString(ToString(ft.past_relative_to)), "\"own\" or \"current\"");

  const StatsConfig& st = c.stats;
  w.Header("stats");
  w.Line("std_mode", TomlString(ToString(st.std_mode)), "\"block_mean\" or \"per_dim\"");
  w.Line("joint_weight", TomlFloat(st.joint_weight), "stored std = std / weight");
  w.Line("other_weight", TomlFloat(st.other_weight));
  w.Line("min_std", TomlFloat(st.min_std), "smaller std -> 1");
  if (st.blocks.empty()) {
    w.Line("blocks", "{}", "per-block std_mode / weight");
  } else {
    for (const BlockNormConfig& b : st.blocks) {
      w.Header("stats.blocks." + TomlKey(b.block));
      if (b.std_mode) w.Line("std_mode", TomlString(ToString(*b.std_mode)));
      if (b.weight) w.Line("weight", TomlFloat(*b.weight));
    }
  }

  const OutputConfig& out = c.output;
  w.Header("output");
  w.Line("dir", TomlString(out.dir), "dataset directory");
  w.Line("work", TomlString(out.work), "work directory (cache)");
  w.Line("shard_rows", std::to_string(out.shard_rows), "rows per shard");
  w.Line("chunk_rows", std::to_string(out.chunk_rows), "HDF5 chunk rows (0 = about 1 MiB per chunk)");
  w.Line("compression", out.compression_level == 0 ? "false" : std::to_string(out.compression_level),
         "false or gzip level 1..9");
  w.Line("shuffle_rows", Bool(out.shuffle_rows));
  w.Line("val_fraction", TomlFloat(out.val_fraction), "share of clips");
  w.Line("seed", std::to_string(out.seed));
  return std::move(w.text());
}

}  // namespace mocapforge::formats
