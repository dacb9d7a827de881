// The stage options (pipeline/stage_options.h): each member of each stage's options, taken
// from the structs by structured bindings (a member added to a struct does not compile here
// until the test names it), changes the stage's cache key unless the key says why it does not;
// and on a real build of the sample excerpt (flat terrain) a changed config setting redoes
// exactly the stages that depend on it.
#include "pipeline/stage_options.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "formats/config.h"
#include "pipeline/stages.h"
#include "tests/support/temp_dir.h"

namespace mocapforge::pipeline {
namespace {
namespace fs = std::filesystem;
using testing::TempDir;

// ---- every member changes its stage's key ------------------------------------------------------

void Perturb(double& v) { v = v * 1.5 + 0.01; }
void Perturb(int& v) { v += 1; }
void Perturb(std::uint64_t& v) { v += 1; }
void Perturb(bool& v) { v = !v; }
template <class E>
  requires std::is_enum_v<E>
void Perturb(E& v) {  // every enum of formats/config.h has at least two values
  v = static_cast<E>((static_cast<int>(v) + 1) % 2);
}
void Perturb(std::optional<double>& v) { v = v ? std::nullopt : std::optional<double>(0.7); }
void Perturb(std::optional<formats::GaitClass>& v) {
  v = v ? std::nullopt : std::optional<formats::GaitClass>(formats::GaitClass::kJog);
}
void Perturb(std::vector<int>& v) { v.push_back(v.empty() ? 1 : v.back() + 10); }
void Perturb(std::vector<std::string>& v) { v.push_back("extra"); }
void Perturb(std::string& v) { v += "-changed"; }
void Perturb(std::vector<formats::GaitOverride>& v) { v.push_back({"*.bvh", formats::GaitClass::kJog}); }

// Calls f(name, member) for every member (nested option structs: every leaf).
template <class F>
void Members(IngestOptions& o, F&& f) {
  auto& [profile, scale, up, fps, mirror, required_frames] = o;
  f("profile", profile), f("scale", scale), f("up", up), f("fps", fps), f("mirror", mirror);
  f("required_frames", required_frames);
}
template <class F>
void Members(LabelOptions& o, F&& f) {
  auto& [contacts, gait, gait_overrides] = o;
  auto& [heel, toe, hysteresis, min_contact_s, min_gap_s, planted_percentile] = contacts;
  auto& [heel_v, heel_h] = heel;
  auto& [toe_v, toe_h] = toe;
  f("heel.velocity_mps", heel_v), f("heel.height_m", heel_h), f("toe.velocity_mps", toe_v);
  f("toe.height_m", toe_h), f("hysteresis", hysteresis), f("min_contact_s", min_contact_s);
  f("min_gap_s", min_gap_s), f("planted_percentile", planted_percentile), f("gait", gait);
  f("gait_overrides", gait_overrides);
}
template <class F>
void Members(TerrainOptions& o, F&& f) {
  auto& [mode, sources, variants, patch_count, patch_size_m, seed, flat_threshold_m, cell_m, height_scale, generated,
         layout, past_frames, facing_sigma_s] = o;
  f("mode", mode), f("sources", sources), f("variants", variants), f("patch_count", patch_count);
  f("patch_size_m", patch_size_m), f("seed", seed), f("flat_threshold_m", flat_threshold_m), f("cell_m", cell_m);
  f("height_scale", height_scale), f("generated", generated), f("layout", layout), f("past_frames", past_frames);
  f("facing_sigma_s", facing_sigma_s);
}
template <class F>
void Members(FeatureOptions& o, F&& f) {
  auto& [rows] = o;
  auto& [layout, rotation, past_relative_to, past_frames, facing_sigma_s, pfnn_units_per_metre] = rows;
  f("layout", layout), f("rotation", rotation), f("past_relative_to", past_relative_to);
  f("past_frames", past_frames), f("facing_sigma_s", facing_sigma_s), f("pfnn_units_per_metre", pfnn_units_per_metre);
}

// For each member of `base`: the key of the options with only that member changed differs
// from the base key, except for the members in `unkeyed` (each keyed some other way, as the key
// function says), whose change leaves it equal.
template <class Options>
void ExpectEveryMemberKeyed(const Options& base, const std::function<std::string(const Options&)>& key,
                            const std::set<std::string>& unkeyed) {
  const std::string base_key = key(base);
  std::set<std::string> seen;
  Options names = base;
  Members(names, [&](const char* name, auto&) {
    seen.insert(name);
    Options changed = base;
    Members(changed, [&](const char* other, auto& member) {
      if (std::string(other) == name) Perturb(member);
    });
    if (unkeyed.count(name)) {
      EXPECT_EQ(key(changed), base_key) << name << " is said not to be in the key";
    } else {
      EXPECT_NE(key(changed), base_key) << name << " changes nothing in the key";
    }
  });
  for (const std::string& name : unkeyed) EXPECT_TRUE(seen.count(name)) << name << " is not a member";
}

const ClipKeyInputs kClip{"sha", "settings", false};

TEST(StageOptionsTest, EveryIngestMemberIsInTheSettingsHash) {
  ExpectEveryMemberKeyed<IngestOptions>(
      StageOptionsFor(formats::Config{}).ingest,
      [](const IngestOptions& o) { return IngestSettingsHash(o, "profile-sha"); }, {"mirror"});
}

TEST(StageOptionsTest, EveryLabelMemberIsInTheLabelsHash) {
  ExpectEveryMemberKeyed<LabelOptions>(
      StageOptionsFor(formats::Config{}).label, [](const LabelOptions& o) { return LabelsHash(o, kClip, "", ""); },
      {"gait_overrides", "planted_percentile"});
}

TEST(StageOptionsTest, EveryTerrainMemberIsInTheKeyInFitModeAndOnlyTheRowsInFlatMode) {
  TerrainOptions fit = StageOptionsFor(formats::Config{}).terrain;
  fit.mode = formats::TerrainMode::kFit;
  ExpectEveryMemberKeyed<TerrainOptions>(fit, TerrainBaseKey, {"sources"});
  TerrainOptions flat = fit;
  flat.mode = formats::TerrainMode::kFlat;
  ExpectEveryMemberKeyed<TerrainOptions>(flat, TerrainBaseKey,
                                         {"sources", "variants", "patch_count", "patch_size_m", "seed",
                                          "flat_threshold_m", "cell_m", "height_scale", "generated"});
}

TEST(StageOptionsTest, EveryFeatureMemberIsInTheFeaturesHash) {
  ExpectEveryMemberKeyed<FeatureOptions>(
      StageOptionsFor(formats::Config{}).features,
      [](const FeatureOptions& o) { return FeaturesHash(o, kClip, "labels", "terrain"); }, {});
}

TEST(StageOptionsTest, DefaultsAreTheConfigs) {
  const formats::LabelsConfig labels;
  const features::ContactOptions contacts;
  EXPECT_EQ(contacts.heel.velocity_mps, labels.contact_velocity_mps);
  EXPECT_EQ(contacts.heel.height_m, labels.contact_height_m);
  EXPECT_EQ(contacts.toe.velocity_mps, labels.toe_velocity_mps());
  EXPECT_EQ(contacts.toe.height_m, labels.toe_height_m());
  EXPECT_EQ(contacts.hysteresis, labels.hysteresis);
  EXPECT_EQ(contacts.min_contact_s, labels.min_contact_s);
  EXPECT_EQ(contacts.min_gap_s, labels.min_gap_s);
}

// ---- a real build redoes exactly the stages a setting reaches -----------------------------------

struct Redone {
  bool ingest, label, terrain, features;
};

// Which stages wrote their clips (rather than finding them up to date).
Redone RedoneBy(const PipelineResult& r) {
  auto redone = [](const auto& stage) {
    EXPECT_EQ(stage.skipped, 0);
    EXPECT_GT(static_cast<int>(stage.clips.size()), 0);
    EXPECT_TRUE(stage.written == 0 || stage.up_to_date == 0) << "partly redone";
    return stage.written > 0;
  };
  return {redone(r.ingest), redone(r.label), redone(r.terrain), redone(r.features)};
}

class StageCacheTest : public ::testing::Test {
 protected:
  PipelineResult Run(const std::function<void(formats::Config*)>& change) {
    formats::Config config;
    config.input.files = {std::string(MOCAPFORGE_SAMPLES_DIR) + "/cmu/01_01_excerpt.bvh"};
    config.input.profile = std::string(MOCAPFORGE_SAMPLES_DIR) + "/profiles/cmu31.toml";
    config.output.work = tmp_ / "work";
    config.output.dir = tmp_ / "out";
    change(&config);
    RunOptions options;
    options.quiet = true;
    options.threads = 2;
    PipelineResult result;
    const Status s = RunPipeline(config, options, Stage::kFeatures, {}, &result);
    EXPECT_TRUE(s.ok()) << s.message();
    return result;
  }
  void Expect(const char* what, const std::function<void(formats::Config*)>& change, Redone expected) {
    Run([](formats::Config*) {});  // back to the base settings
    const Redone got = RedoneBy(Run(change));
    EXPECT_EQ(got.ingest, expected.ingest) << what << ": ingest";
    EXPECT_EQ(got.label, expected.label) << what << ": label";
    EXPECT_EQ(got.terrain, expected.terrain) << what << ": terrain";
    EXPECT_EQ(got.features, expected.features) << what << ": features";
  }
  TempDir tmp_;
};

TEST_F(StageCacheTest, EachSettingRedoesItsStageAndTheOnesAfter) {
  Run([](formats::Config*) {});
  EXPECT_FALSE(RedoneBy(Run([](formats::Config*) {})).ingest) << "a rerun redoes nothing";
  Expect("input.scale", [](formats::Config* c) { c->input.scale = 0.06; }, {true, true, true, true});
  // Past windows longer than the trajectory's second need more frames: an ingest setting.
  Expect("features.past_frames", [](formats::Config* c) { c->features.past_frames = {1, 10, 20, 30, 70}; },
         {true, true, true, true});
  Expect("features.past_frames (within a second)",
         [](formats::Config* c) { c->features.past_frames = {1, 10, 20, 30, 41}; }, {false, false, true, true});
  Expect("labels.hysteresis", [](formats::Config* c) { c->labels.hysteresis = 1.5; }, {false, true, true, true});
  Expect("labels.gait", [](formats::Config* c) { c->labels.gait = formats::GaitClass::kWalk; },
         {false, true, true, true});
  Expect("features.rotation", [](formats::Config* c) { c->features.rotation = formats::RotationEncoding::kQuat; },
         {false, false, false, true});
  Expect("features.past_relative_to",
         [](formats::Config* c) { c->features.past_relative_to = formats::PastFrame::kCurrent; },
         {false, false, false, true});
  Expect("terrain.variants (flat mode)", [](formats::Config* c) { c->terrain.variants = 3; },
         {false, false, false, false});
}

}  // namespace
}  // namespace mocapforge::pipeline
