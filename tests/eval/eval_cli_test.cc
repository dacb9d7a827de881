// `mocapforge eval` end to end (docs/eval.md): the demo capture against its own config gives its
// reference's figures; noise on its rotations raises the joint angle update and the foot
// skating; a capture turning one joint at a constant rate gives the exact value at 120, 60 and
// 50 fps; a built dataset works as the reference; bad input gives the documented exit codes
// and messages. Copies of the capture are written here with formats/bvh.h.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "formats/bvh.h"
#include "formats/file_io.h"
#include "tests/support/run_program.h"
#include "tests/support/temp_dir.h"

namespace mocapforge {
namespace {

using testing::RunProgram;
using testing::TempDir;

const std::string kSamples = MOCAPFORGE_SAMPLES_DIR;
const std::string kCapture = kSamples + "/cmu/01_01_excerpt.bvh";
const std::string kDemo = kSamples + "/demo.toml";

formats::BvhFile ReadCapture() {
  formats::BvhReader reader;
  formats::BvhFile file;
  const Status s = reader.Read(kCapture, &file);
  EXPECT_TRUE(s.ok()) << s.message();
  return file;
}

nlohmann::json EvalJson(const std::vector<std::string>& args) {
  std::vector<std::string> all = {"eval", "--json"};
  all.insert(all.end(), args.begin(), args.end());
  const testing::RunResult r = RunProgram(MOCAPFORGE_BINARY, all);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << r.out;
  return j;
}

// Every numeric field of two columns, recursively, to `tolerance`.
void ExpectSameFigures(const nlohmann::json& a, const nlohmann::json& b, double tolerance, const std::string& where) {
  ASSERT_EQ(a.type(), b.type()) << where;
  if (a.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (it.key() == "name" || it.key() == "path") continue;
      ASSERT_TRUE(b.contains(it.key())) << where << "." << it.key();
      ExpectSameFigures(it.value(), b[it.key()], tolerance, where + "." + it.key());
    }
  } else if (a.is_number()) {
    EXPECT_NEAR(a.get<double>(), b.get<double>(), tolerance) << where;
  } else {
    EXPECT_EQ(a, b) << where;
  }
}

TEST(EvalCli, DemoCaptureGivesTheFiguresOfItsReference) {
  const nlohmann::json j = EvalJson({kCapture, "--reference", kDemo});
  ASSERT_EQ(j["motion"].size(), 1u);
  ASSERT_TRUE(j["reference"].is_object());
  EXPECT_EQ(j["reference_kind"], "config");
  EXPECT_EQ(j["fps"], 60.0);
  ExpectSameFigures(j["motion"][0], j["reference"], 1e-9, "column");
  // Invariants of a real capture: 31 rotation joints, ten seconds at 60 fps, plausible figures.
  const nlohmann::json& m = j["motion"][0];
  EXPECT_EQ(m["rotation_joints"], 31);
  EXPECT_EQ(m["frames"], 600);
  EXPECT_GT(m["joint_angle_update_dps"].get<double>(), 10.0);
  EXPECT_LT(m["joint_angle_update_dps"].get<double>(), 300.0);
  EXPECT_GT(m["foot_skating_mps"].get<double>(), 0.0);
  EXPECT_LT(m["foot_skating_mps"].get<double>(), 0.3);
  EXPECT_GT(m["contact_samples"].get<int>(), 0);
  double gait_sum = 0.0;
  for (const auto& [name, share] : m["gait_share"].items()) gait_sum += share.get<double>();
  EXPECT_NEAR(gait_sum, 1.0, 1e-12);
  for (const char* k : {"left_heel", "left_toe", "right_heel", "right_toe", "left_foot", "right_foot"}) {
    EXPECT_GE(m["duty_factor"][k].get<double>(), 0.0) << k;
    EXPECT_LE(m["duty_factor"][k].get<double>(), 1.0) << k;
  }
  EXPECT_GE(m["duty_factor"]["left_foot"].get<double>(), m["duty_factor"]["left_heel"].get<double>());
  EXPECT_EQ(m["penetration"]["ground"], "flat floor (each clip's estimate)");
  EXPECT_GE(m["penetration"]["max_m"].get<double>(), m["penetration"]["mean_m"].get<double>());
}

TEST(EvalCli, JsonHasTheDocumentedFields) {
  const nlohmann::json j = EvalJson({kCapture});
  for (const char* k : {"fps", "reference_kind", "motion", "reference", "warnings"}) EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_TRUE(j["reference"].is_null());
  EXPECT_EQ(j["reference_kind"], "none");
  const nlohmann::json& m = j["motion"][0];
  for (const char* k : {"name", "path", "clips", "frames", "seconds", "rotation_joints", "joint_angle_update_dps",
                        "foot_skating_mps", "contact_samples", "penetration", "duty_factor", "gait_share"}) {
    EXPECT_TRUE(m.contains(k)) << k;
  }
  for (const char* k : {"ground", "mean_m", "max_m", "share_below", "off_terrain_samples"}) {
    EXPECT_TRUE(m["penetration"].contains(k)) << k;
  }
  for (const char* k : {"stand", "walk", "jog", "jump", "crouch"}) EXPECT_TRUE(m["gait_share"].contains(k)) << k;
  EXPECT_EQ(m["name"], "01_01_excerpt.bvh");
}

TEST(EvalCli, TableHasOneColumnPerFileAndTheReference) {
  const testing::RunResult r = RunProgram(MOCAPFORGE_BINARY, {"eval", kCapture, "--reference", kDemo});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("01_01_excerpt.bvh  reference"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("joint angle update (deg/s)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("foot skating (m/s)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("duty left_foot"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("gait walk"), std::string::npos) << r.out;
}

// Noise on every rotation channel (0.4 degrees, uniform, seeded) of the capture.
TEST(EvalCli, NoiseOnRotationsRaisesJointAngleUpdateAndFootSkating) {
  const TempDir dir;
  formats::BvhFile file = ReadCapture();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> noise(-0.4, 0.4);
  for (std::size_t f = 0; f < file.frame_count; ++f) {
    for (const formats::BvhJoint& joint : file.joints) {
      for (std::size_t c = 0; c < joint.channel_count; ++c) {
        if (formats::IsPosition(joint.channels[c])) continue;
        file.motion[f * file.channel_count + joint.first_channel + c] += noise(rng);
      }
    }
  }
  const std::string noisy = dir / "noisy.bvh";
  ASSERT_TRUE(formats::WriteBvhFile(file, noisy).ok());
  const nlohmann::json j = EvalJson({noisy, "--reference", kDemo});
  const nlohmann::json& m = j["motion"][0];
  const nlohmann::json& ref = j["reference"];
  EXPECT_GT(m["joint_angle_update_dps"].get<double>(), ref["joint_angle_update_dps"].get<double>() + 10.0);
  EXPECT_GT(m["foot_skating_mps"].get<double>(), ref["foot_skating_mps"].get<double>() * 1.2);
}

// The capture held at its frame 1 pose, with the Zrotation channel of LeftForeArm (the first of
// its channels Z Y X, so the relative rotation of consecutive frames is exactly that turn)
// advancing at 120 degrees per second: of 31 rotation joints one turns, so the figure is
// exactly 120 / 31 deg/s at any source rate (the canonical 60 fps picks or slerps frames).
std::string ConstantRate(const TempDir& dir, double fps) {
  const formats::BvhFile source = ReadCapture();
  formats::BvhFile file = source;
  file.frame_time_s = 1.0 / fps;
  file.frame_count = static_cast<std::size_t>(std::lround(10.0 * fps));
  file.motion.resize(file.frame_count * file.channel_count);
  std::size_t column = 0;
  for (const formats::BvhJoint& joint : file.joints) {
    if (joint.name == "LeftForeArm") column = joint.first_channel;
  }
  EXPECT_GT(column, 0u);
  for (std::size_t f = 0; f < file.frame_count; ++f) {
    for (std::size_t c = 0; c < file.channel_count; ++c) file.motion[f * file.channel_count + c] = source.row(1)[c];
    file.motion[f * file.channel_count + column] = source.row(1)[column] + 120.0 * static_cast<double>(f) / fps;
  }
  const std::string path = dir / ("constant_" + std::to_string(static_cast<int>(fps)) + ".bvh");
  EXPECT_TRUE(formats::WriteBvhFile(file, path).ok());
  return path;
}

TEST(EvalCli, ConstantRateGivesTheExactValueAtEveryFrameRate) {
  const TempDir dir;
  for (double fps : {120.0, 60.0, 50.0}) {
    const nlohmann::json j = EvalJson({ConstantRate(dir, fps), "--reference", kDemo});
    const nlohmann::json& m = j["motion"][0];
    EXPECT_EQ(m["rotation_joints"], 31) << fps;
    EXPECT_NEAR(m["joint_angle_update_dps"].get<double>(), 120.0 / 31.0, 1e-9) << fps;
    // The feet do not move: no skating.
    EXPECT_NEAR(m["foot_skating_mps"].get<double>(), 0.0, 1e-12) << fps;
  }
}

// The reference pools its clips by adding sums: with two clips of equal length and skeleton its
// joint angle update is the mean of theirs, and its counts are their sums.
TEST(EvalCli, ReferencePoolsItsClips) {
  const TempDir dir;
  const std::string constant = ConstantRate(dir, 60.0);
  const std::string path = dir.Write("two.toml", "[input]\nfiles = [\"" + kCapture + "\", \"" + constant +
                                                     "\"]\nprofile = \"" + kSamples + "/profiles/cmu31.toml\"\n");
  const nlohmann::json j = EvalJson({kCapture, constant, "--reference", path});
  ASSERT_EQ(j["motion"].size(), 2u);
  const nlohmann::json &a = j["motion"][0], &b = j["motion"][1], &ref = j["reference"];
  ASSERT_EQ(a["frames"], b["frames"]);
  EXPECT_EQ(ref["clips"], 2);
  EXPECT_EQ(ref["frames"].get<long>(), a["frames"].get<long>() + b["frames"].get<long>());
  EXPECT_EQ(ref["contact_samples"].get<long>(), a["contact_samples"].get<long>() + b["contact_samples"].get<long>());
  EXPECT_NEAR(ref["joint_angle_update_dps"].get<double>(),
              (a["joint_angle_update_dps"].get<double>() + b["joint_angle_update_dps"].get<double>()) / 2.0, 1e-9);
  EXPECT_NEAR(ref["gait_share"]["stand"].get<double>(),
              (a["gait_share"]["stand"].get<double>() + b["gait_share"]["stand"].get<double>()) / 2.0, 1e-12);
}

TEST(EvalCli, BuiltDatasetAsTheReference) {
  const TempDir dir;
  std::string config;
  ASSERT_TRUE(formats::ReadFileInto(kDemo, &config).ok());
  const std::string out = dir / "out";
  std::string text = "[input]\nfiles = [\"" + kSamples + "/cmu/*.bvh\"]\nprofile = \"" + kSamples +
                     "/profiles/cmu31.toml\"\nmirror = true\n[terrain]\nmode = \"flat\"\n[output]\ndir = \"" + out +
                     "\"\nwork = \"" + (dir / "work") + "\"\n";
  const std::string path = dir.Write("flat.toml", text);
  const testing::RunResult build = RunProgram(MOCAPFORGE_BINARY, {"build", path, "-q"});
  ASSERT_EQ(build.exit_code, 0) << build.err;
  const nlohmann::json from_dataset = EvalJson({kCapture, "--reference", out});
  const nlohmann::json from_config = EvalJson({kCapture, "--reference", path});
  EXPECT_EQ(from_dataset["reference_kind"], "dataset");
  EXPECT_EQ(from_dataset["reference"]["clips"], 1);  // the mirror image is not a capture
  ExpectSameFigures(from_dataset["reference"], from_config["reference"], 1e-12, "reference");
  ExpectSameFigures(from_dataset["motion"][0], from_dataset["reference"], 1e-9, "column");
}

TEST(EvalCli, BadInputExitCodesAndMessages) {
  const TempDir dir;
  const std::string bad = dir.Write("bad.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 x\n");
  testing::RunResult r = RunProgram(MOCAPFORGE_BINARY, {"eval", bad});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find(bad + ":4:14: expected a number"), std::string::npos) << r.err;
  r = RunProgram(MOCAPFORGE_BINARY, {"eval", bad, "--reference", kDemo});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find(bad + ":4:14:"), std::string::npos) << r.err;

  // One joint renamed: the skeleton no longer matches the reference's.
  std::string capture;
  ASSERT_TRUE(formats::ReadFileInto(kCapture, &capture).ok());
  const std::size_t at = capture.find("JOINT LeftToeBase");
  ASSERT_NE(at, std::string::npos);
  capture.replace(at, 17, "JOINT LeftToe");
  const std::string renamed = dir.Write("renamed.bvh", capture);
  r = RunProgram(MOCAPFORGE_BINARY, {"eval", renamed, "--reference", kDemo});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find(renamed + ": the skeleton does not match the reference's"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("missing joints: LeftToeBase; joints not in the reference: LeftToe"), std::string::npos) << r.err;

  r = RunProgram(MOCAPFORGE_BINARY, {"eval", dir / "missing.bvh"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("missing.bvh"), std::string::npos) << r.err;
  std::filesystem::create_directory(dir / "empty");
  r = RunProgram(MOCAPFORGE_BINARY, {"eval", kCapture, "--reference", dir / "empty"});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("not a dataset directory"), std::string::npos) << r.err;
  r = RunProgram(MOCAPFORGE_BINARY, {"eval", kCapture, "--reference", dir / "missing.toml"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  const std::string terrain = dir.Write("ground.txt", "0 0 0\n0 x 0\n");
  r = RunProgram(MOCAPFORGE_BINARY, {"eval", kCapture, "--terrain", terrain});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find(terrain + ":2:3:"), std::string::npos) << r.err;
}

TEST(EvalCli, UsageErrorsExitTwo) {
  EXPECT_EQ(RunProgram(MOCAPFORGE_BINARY, {"eval"}).exit_code, 2);
  EXPECT_EQ(RunProgram(MOCAPFORGE_BINARY, {"eval", kCapture, "--no-such-option"}).exit_code, 2);
  const testing::RunResult r = RunProgram(MOCAPFORGE_BINARY, {"eval", kCapture, "--terrain", "ground.xyz"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("expected a heightmap"), std::string::npos) << r.err;
}

// A heightmap 1 m above the capture's floor: the feet are below it nearly everywhere.
TEST(EvalCli, TerrainAboveTheFeetIsPenetrated) {
  const TempDir dir;
  std::string grid;
  for (int z = 0; z < 201; ++z) {
    for (int x = 0; x < 201; ++x) grid += (x ? " 2" : "2");
    grid += "\n";
  }
  const std::string terrain = dir.Write("raised.txt", grid);
  // cell 0.1 m, origin 0: covers x, z in [0, 20] m; heights 2 m.
  const nlohmann::json j = EvalJson({kCapture, "--terrain", terrain, "--terrain-cell", "0.1"});
  const nlohmann::json& p = j["motion"][0]["penetration"];
  EXPECT_EQ(p["ground"], "terrain " + terrain);
  const long off = p["off_terrain_samples"].get<long>();
  if (p["mean_m"].is_null()) {
    ADD_FAILURE() << "no foot sample over the terrain: " << p.dump();
    return;
  }
  EXPECT_GT(p["mean_m"].get<double>(), 1.0) << p.dump() << " off " << off;
  EXPECT_NEAR(p["share_below"].get<double>(), 1.0, 1e-12);

  // The same as a mesh: one quad at y = 2 m over x, z in [-50, 50] m; every foot point is over it.
  const std::string mesh = dir.Write("raised.obj", "v -50 2 -50\nv 50 2 -50\nv 50 2 50\nv -50 2 50\nf 1 4 3 2\n");
  const nlohmann::json k = EvalJson({kCapture, "--terrain", mesh});
  const nlohmann::json& q = k["motion"][0]["penetration"];
  EXPECT_EQ(q["off_terrain_samples"], 0);
  EXPECT_NEAR(q["share_below"].get<double>(), 1.0, 1e-12);
  EXPECT_GT(q["mean_m"].get<double>(), 1.0);
  EXPECT_GT(q["max_m"].get<double>(), q["mean_m"].get<double>());
}

}  // namespace
}  // namespace mocapforge
