// Tests of the BVH reader and writer (formats/bvh.h) and of PositionOf (formats/status.h):
// a table of malformed files with one defect each and the exact message each must give,
// accepted spellings that must parse to exactly the same BvhFile as the clean text, channel
// layouts, Write -> Parse round trips on the corpus, and BvhReader's buffer reuse.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "formats/bvh.h"
#include "formats/status.h"
#include "tests/support/temp_dir.h"

namespace mocapforge::formats {
namespace {

using C = BvhChannel;

// ---- the clean base file ----------------------------------------------------------------
// 3 joints (a 6-channel root, two 3-channel joints in different orders), one End Site,
// 3 frames of 12 values. Line numbers (used by the expected messages below):
//   1 HIERARCHY            8 OFFSET (Spine)     15 {                 22 Frames: 3
//   2 ROOT Hips            9 CHANNELS (Spine)   16 OFFSET (End Site) 23 Frame Time
//   3 {                   10 JOINT Head         17 }                 24 row 1
//   4 OFFSET (Hips)       11 {                  18 } (Head)          25 row 2
//   5 CHANNELS (Hips)     12 OFFSET (Head)      19 } (Spine)         26 row 3
//   6 JOINT Spine         13 CHANNELS (Head)    20 } (Hips)
//   7 {                   14 End Site           21 MOTION
const std::string kClean =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "\tOFFSET 0.5 -0.5 3\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "\tJOINT Spine\n"
    "\t{\n"
    "\t\tOFFSET 0 10 0.00001\n"
    "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
    "\t\tJOINT Head\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0 5 0\n"
    "\t\t\tCHANNELS 3 Xrotation Yrotation Zrotation\n"
    "\t\t\tEnd Site\n"
    "\t\t\t{\n"
    "\t\t\t\tOFFSET 0 2 0.5\n"
    "\t\t\t}\n"
    "\t\t}\n"
    "\t}\n"
    "}\n"
    "MOTION\n"
    "Frames: 3\n"
    "Frame Time: 0.0333333\n"
    "1 2 3 10 20 30 0.5 -0.5 3 0 0 0\n"
    "1.5 2 3 11 21 31 1 2 3 4 5 6\n"
    "2 2.5 3 12 22 32 -1 -2 -3 -4 -5 0.00001\n";

// The BvhFile kClean must parse to, written out by hand.
BvhFile CleanFile() {
  BvhFile f;
  BvhJoint hips;
  hips.name = "Hips";
  hips.parent = -1;
  hips.offset = {0.5, -0.5, 3};
  hips.channel_count = 6;
  hips.channels = {C::kXposition, C::kYposition, C::kZposition,
                   C::kZrotation, C::kXrotation, C::kYrotation};
  hips.first_channel = 0;
  hips.line = 2;
  BvhJoint spine;
  spine.name = "Spine";
  spine.parent = 0;
  spine.offset = {0, 10, 0.00001};
  spine.channel_count = 3;
  spine.channels[0] = C::kZrotation;
  spine.channels[1] = C::kXrotation;
  spine.channels[2] = C::kYrotation;
  spine.first_channel = 6;
  spine.line = 6;
  BvhJoint head;
  head.name = "Head";
  head.parent = 1;
  head.offset = {0, 5, 0};
  head.channel_count = 3;
  head.channels[0] = C::kXrotation;
  head.channels[1] = C::kYrotation;
  head.channels[2] = C::kZrotation;
  head.first_channel = 9;
  head.has_end_site = true;
  head.end_site = {0, 2, 0.5};
  head.line = 10;
  f.joints = {hips, spine, head};
  f.frame_count = 3;
  f.frame_time_s = 0.0333333;
  f.channel_count = 12;
  f.motion = {1,   2,   3, 10, 20, 30, 0.5, -0.5, 3,  0,  0,  0,        //
              1.5, 2,   3, 11, 21, 31, 1,   2,    3,  4,  5,  6,        //
              2,   2.5, 3, 12, 22, 32, -1,  -2,   -3, -4, -5, 0.00001};
  return f;
}

// ---- helpers ----------------------------------------------------------------------------

// `text` with the first occurrence of `from` replaced by `to`; fails the test if absent.
std::string Sub(std::string text, std::string_view from, std::string_view to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << "test fixture bug: '" << from << "' not found";
    return text;
  }
  text.replace(at, from.size(), to);
  return text;
}

std::string SubAll(const std::string& text, std::string_view from, std::string_view to) {
  std::string out;
  std::size_t pos = 0;
  for (std::size_t at; (at = text.find(from, pos)) != std::string::npos; pos = at + from.size()) {
    out.append(text, pos, at - pos);
    out.append(to);
  }
  out.append(text, pos, std::string::npos);
  return out;
}

// Everything before `marker` (the file cut just before it).
std::string CutBefore(const std::string& text, std::string_view marker) {
  const std::size_t at = text.find(marker);
  if (at == std::string::npos) ADD_FAILURE() << "test fixture bug: '" << marker << "' not found";
  return text.substr(0, at);
}

// Rewrites the numbers of OFFSET lines and MOTION rows (never counts) with `respell`.
template <typename Fn>
std::string RespellNumbers(const std::string& text, Fn respell) {
  std::string out;
  std::size_t pos = 0;
  bool in_rows = false;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    std::string line = text.substr(pos, eol - pos);
    const std::size_t first = line.find_first_not_of(" \t");
    const bool offset_line = first != std::string::npos && line.compare(first, 6, "OFFSET") == 0;
    if (offset_line || in_rows) {
      std::string rebuilt;
      std::size_t i = 0;
      while (i < line.size()) {
        if (line[i] == ' ' || line[i] == '\t') {
          rebuilt += line[i++];
          continue;
        }
        std::size_t j = i;
        while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
        const std::string token = line.substr(i, j - i);
        rebuilt += token == "OFFSET" ? token : respell(token);
        i = j;
      }
      line = rebuilt;
    }
    if (line.rfind("Frame Time:", 0) == 0) in_rows = true;
    out += line;
    if (eol < text.size()) out += '\n';
    pos = eol + 1;
  }
  return out;
}

std::string Parse(std::string_view text, BvhFile* out, std::string_view source = "t.bvh") {
  const Status s = ParseBvh(text, source, out);
  if (s.ok()) return "OK";
  EXPECT_EQ(s.kind(), ErrorKind::kBadInput) << s.message();
  return s.message();
}

std::string ErrorOf(std::string_view text) {
  BvhFile f;
  return Parse(text, &f);
}

// Structural equality of two files, field by field; `compare_lines` also checks BvhJoint::line.
void ExpectSameFile(const BvhFile& actual, const BvhFile& expected, bool compare_lines = true) {
  ASSERT_EQ(actual.joints.size(), expected.joints.size());
  for (std::size_t j = 0; j < expected.joints.size(); ++j) {
    const BvhJoint& a = actual.joints[j];
    const BvhJoint& e = expected.joints[j];
    SCOPED_TRACE("joint " + std::to_string(j) + " '" + e.name + "'");
    EXPECT_EQ(a.name, e.name);
    EXPECT_EQ(a.parent, e.parent);
    EXPECT_EQ(a.offset, e.offset);
    EXPECT_EQ(a.channel_count, e.channel_count);
    for (std::size_t c = 0; c < e.channel_count; ++c) {
      EXPECT_EQ(a.channels[c], e.channels[c]);
    }
    EXPECT_EQ(a.first_channel, e.first_channel);
    EXPECT_EQ(a.has_end_site, e.has_end_site);
    if (e.has_end_site) {
      EXPECT_EQ(a.end_site, e.end_site);
    }
    if (compare_lines) {
      EXPECT_EQ(a.line, e.line);
    }
  }
  EXPECT_EQ(actual.frame_count, expected.frame_count);
  EXPECT_EQ(actual.channel_count, expected.channel_count);
  // Bit-identical, not merely equal (so -0.0 vs 0.0 or a last-bit rounding shows up).
  EXPECT_EQ(std::memcmp(&actual.frame_time_s, &expected.frame_time_s, sizeof(double)), 0)
      << actual.frame_time_s << " vs " << expected.frame_time_s;
  ASSERT_EQ(actual.motion.size(), expected.motion.size());
  for (std::size_t i = 0; i < expected.motion.size(); ++i) {
    if (std::memcmp(&actual.motion[i], &expected.motion[i], sizeof(double)) != 0) {
      ADD_FAILURE() << "motion value " << i << ": " << actual.motion[i] << " vs "
                    << expected.motion[i];
      break;
    }
  }
}

std::string CorpusPath(const std::string& relative) {
  return std::string(MOCAPFORGE_CORPUS_DIR) + "/" + relative;
}

const std::vector<std::string>& CorpusFiles() {
  static const std::vector<std::string> files = {
      CorpusPath("cmu/01_01.bvh"),
      CorpusPath("bandai/dataset-2_run_normal_001.bvh"),
      CorpusPath("bandai/dataset-2_walk-turn-left_normal_001.bvh"),
      CorpusPath("bandai/dataset-2_walk_normal_001.bvh"),
      CorpusPath("bandai/dataset-2_wave-both-hands_normal_001.bvh"),
  };
  return files;
}

using ScratchDir = ::mocapforge::testing::TempDir;  // tests/support/temp_dir.h

// ---- the clean file ---------------------------------------------------------------------

TEST(BvhReader, CleanFileParsesToTheHandWrittenStructure) {
  BvhFile f;
  ASSERT_EQ(Parse(kClean, &f), "OK");
  ExpectSameFile(f, CleanFile());
  EXPECT_NEAR(f.fps(), 30.0, 1e-4);
  EXPECT_EQ(f.row(1)[0], 1.5);
  EXPECT_EQ(f.row(2)[11], 0.00001);
}

TEST(BvhReader, ChannelNamesAndHelpers) {
  EXPECT_EQ(ChannelName(C::kXposition), "Xposition");
  EXPECT_EQ(ChannelName(C::kYposition), "Yposition");
  EXPECT_EQ(ChannelName(C::kZposition), "Zposition");
  EXPECT_EQ(ChannelName(C::kXrotation), "Xrotation");
  EXPECT_EQ(ChannelName(C::kYrotation), "Yrotation");
  EXPECT_EQ(ChannelName(C::kZrotation), "Zrotation");
  EXPECT_TRUE(IsPosition(C::kZposition));
  EXPECT_FALSE(IsPosition(C::kXrotation));
  EXPECT_EQ(ChannelAxis(C::kYposition), 1);
  EXPECT_EQ(ChannelAxis(C::kZrotation), 2);
}

// ---- malformed files: one defect each, exact message ------------------------------------

struct BadCase {
  const char* name;
  std::string text;
  std::string message;  // the full "t.bvh:line:column: message"
};

std::vector<BadCase> BadCases() {
  const std::string& b = kClean;
  const std::string rows = "1 2 3 10 20 30 0.5 -0.5 3 0 0 0\n";
  const std::string row2 = "1.5 2 3 11 21 31 1 2 3 4 5 6\n";
  const std::string kChannelList =
      " (Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation), found ";
  return {
      // The file as a whole.
      {"empty file", "", "t.bvh:1:1: empty file, expected 'HIERARCHY'"},
      {"only white space", " \n\t\r\n  ", "t.bvh:3:3: empty file, expected 'HIERARCHY'"},
      {"binary garbage", std::string("\0\0\x01\xff garbage", 12),
       "t.bvh:1:1: expected 'HIERARCHY', found binary data (byte 0x00)"},
      {"NUL byte after HIERARCHY", Sub(b, "ROOT Hips", std::string("\0OOT Hips", 9)),
       "t.bvh:2:1: expected 'ROOT', found binary data (byte 0x00)"},
      {"missing HIERARCHY", Sub(b, "HIERARCHY\n", ""),
       "t.bvh:1:1: expected 'HIERARCHY', found 'ROOT'"},
      {"missing ROOT", "HIERARCHY\nMOTION\nFrames: 1\nFrame Time: 0.1\n1\n",
       "t.bvh:2:1: expected 'ROOT', found 'MOTION'"},
      {"JOINT at the top level", Sub(b, "ROOT Hips", "JOINT Hips"),
       "t.bvh:2:1: expected 'ROOT', found 'JOINT'"},
      {"ROOT inside a joint", Sub(b, "JOINT Spine", "ROOT Spine"),
       "t.bvh:6:2: expected OFFSET, CHANNELS, JOINT, End Site or '}' in joint 'Hips', found "
       "'ROOT'"},
      // Truncated hierarchy.
      {"EOF inside a joint", CutBefore(b, "\t\tJOINT Head"),
       "t.bvh:10:1: unexpected end of file in the hierarchy: expected '}' to close joint "
       "'Spine' (line 6)"},
      {"EOF after ROOT name", "HIERARCHY\nROOT Hips",
       "t.bvh:2:10: expected '{' to open joint 'Hips', found end of file"},
      {"EOF inside OFFSET", CutBefore(b, " 0.00001\n"),
       "t.bvh:8:14: expected a number as the z value of OFFSET, found end of file"},
      {"EOF inside End Site", CutBefore(b, "\t\t\t\tOFFSET 0 2"),
       "t.bvh:16:1: expected 'OFFSET', found end of file"},
      {"EOF before End Site '}'", CutBefore(b, "\t\t\t}\n\t\t}"),
       "t.bvh:17:1: expected '}' to close the End Site of 'Head', found end of file"},
      {"EOF inside CHANNELS", CutBefore(b, " Xrotation Yrotation\n\t\tJOINT"),
       "t.bvh:9:23: expected channel 2 of 3" + kChannelList + "end of file"},
      // Braces.
      {"extra '}'", Sub(b, "}\nMOTION", "}\n}\nMOTION"),
       "t.bvh:21:1: expected 'ROOT' or 'MOTION', found '}'"},
      {"missing '}'", Sub(b, "\t}\n}\nMOTION", "\t}\nMOTION"),
       "t.bvh:20:1: expected OFFSET, CHANNELS, JOINT, End Site or '}' in joint 'Hips', found "
       "'MOTION'"},
      {"missing '{'", Sub(b, "\tJOINT Spine\n\t{\n", "\tJOINT Spine\n"),
       "t.bvh:7:3: expected '{' to open joint 'Spine', found 'OFFSET'"},
      {"End without Site", Sub(b, "End Site", "End Sight"),
       "t.bvh:14:8: expected 'Site', found 'Sight'"},
      {"End Site without '{'", Sub(b, "End Site\n\t\t\t{\n", "End Site\n"),
       "t.bvh:15:5: expected '{' to open the End Site of 'Head', found 'OFFSET'"},
      {"two End Sites", Sub(b, "\t\t\t}\n\t\t}", "\t\t\t}\n\t\t\tEnd Site { OFFSET 0 0 0 }\n\t\t}"),
       "t.bvh:18:4: duplicate End Site in joint 'Head'"},
      {"unknown keyword in a joint", Sub(b, "\t\tOFFSET 0 10", "\t\tOFSET 0 10"),
       "t.bvh:8:3: expected OFFSET, CHANNELS, JOINT, End Site or '}' in joint 'Spine', found "
       "'OFSET'"},
      // Channels.
      {"unknown channel name", Sub(b, "CHANNELS 3 Zrotation", "CHANNELS 3 Wrotation"),
       "t.bvh:9:14: expected channel 1 of 3" + kChannelList + "'Wrotation'"},
      {"duplicated channel", Sub(b, "3 Zrotation Xrotation Yrotation", "3 Zrotation Xrotation Zrotation"),
       "t.bvh:9:34: duplicate channel 'Zrotation' in joint 'Spine'"},
      {"duplicated channel, other case", Sub(b, "3 Zrotation Xrotation Yrotation", "3 Zrotation Xrotation zROTATION"),
       "t.bvh:9:34: duplicate channel 'Zrotation' in joint 'Spine'"},
      {"channel count 7", Sub(b, "CHANNELS 3 Zrotation", "CHANNELS 7 Zrotation"),
       "t.bvh:9:12: expected a channel count from 0 to 6, found '7'"},
      {"channel count x", Sub(b, "CHANNELS 3 Zrotation", "CHANNELS x Zrotation"),
       "t.bvh:9:12: expected a channel count from 0 to 6, found 'x'"},
      {"channel count -1", Sub(b, "CHANNELS 3 Zrotation", "CHANNELS -1 Zrotation"),
       "t.bvh:9:12: expected a channel count from 0 to 6, found '-1'"},
      {"channel count 3.0", Sub(b, "CHANNELS 3 Zrotation", "CHANNELS 3.0 Zrotation"),
       "t.bvh:9:12: expected a channel count from 0 to 6, found '3.0'"},
      {"channel count 2^32+3", Sub(b, "CHANNELS 3 Zrotation", "CHANNELS 4294967299 Zrotation"),
       "t.bvh:9:12: expected a channel count from 0 to 6, found '4294967299'"},
      {"fewer channel names than the count", Sub(b, "3 Zrotation Xrotation Yrotation", "3 Zrotation Xrotation"),
       "t.bvh:10:3: expected channel 3 of 3" + kChannelList + "'JOINT'"},
      {"more channel names than the count", Sub(b, "3 Zrotation Xrotation Yrotation", "2 Zrotation Xrotation Yrotation"),
       "t.bvh:9:34: expected OFFSET, CHANNELS, JOINT, End Site or '}' in joint 'Spine', found "
       "'Yrotation'"},
      {"CHANNELS after a child joint",
       Sub(Sub(b, "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n", ""), "\t}\n}\nMOTION",
           "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n\t}\n}\nMOTION"),
       "t.bvh:18:3: expected CHANNELS before the child joints of 'Spine'"},
      {"duplicate CHANNELS", Sub(b, "\t\tJOINT Head", "\t\tCHANNELS 1 Xrotation\n\t\tJOINT Head"),
       "t.bvh:10:3: duplicate CHANNELS in joint 'Spine'"},
      // Offsets.
      {"duplicate OFFSET", Sub(b, "\t\tOFFSET 0 10 0.00001\n", "\t\tOFFSET 0 10 0.00001\n\t\tOFFSET 0 1 0\n"),
       "t.bvh:9:3: duplicate OFFSET in joint 'Spine'"},
      {"missing OFFSET", Sub(b, "\t\t\tOFFSET 0 5 0\n", ""),
       "t.bvh:17:3: expected OFFSET in joint 'Head' before '}'"},
      {"non-numeric OFFSET", Sub(b, "OFFSET 0 10 0.00001", "OFFSET 0 ten 0.00001"),
       "t.bvh:8:12: expected a number as the y value of OFFSET, found 'ten'"},
      {"OFFSET with two values", Sub(b, "OFFSET 0 10 0.00001", "OFFSET 0 10"),
       "t.bvh:9:3: expected a number as the z value of OFFSET, found 'CHANNELS'"},
      {"OFFSET 1.0abc", Sub(b, "OFFSET 0.5 -0.5 3", "OFFSET 1.0abc -0.5 3"),
       "t.bvh:4:9: expected a number as the x value of OFFSET, found '1.0abc'"},
      {"OFFSET nan", Sub(b, "OFFSET 0.5 -0.5 3", "OFFSET 0.5 nan 3"),
       "t.bvh:4:13: expected a finite number as the y value of OFFSET, found 'nan'"},
      {"OFFSET 1e400", Sub(b, "OFFSET 0.5 -0.5 3", "OFFSET 0.5 -0.5 1e400"),
       "t.bvh:4:18: expected a finite number as the z value of OFFSET, found '1e400' (out of "
       "range)"},
      {"End Site OFFSET inf", Sub(b, "OFFSET 0 2 0.5", "OFFSET 0 inf 0.5"),
       "t.bvh:16:14: expected a finite number as the y value of OFFSET, found 'inf'"},
      // Names.
      {"duplicate joint names", Sub(b, "JOINT Head", "JOINT Spine"),
       "t.bvh:10:9: duplicate joint name 'Spine' (first defined at line 6)"},
      {"joint with no name", Sub(b, "JOINT Spine", "JOINT"),
       "t.bvh:6:7: expected a joint name after JOINT, found end of line"},
      {"ROOT with only a brace", Sub(b, "ROOT Hips\n{", "ROOT {"),
       "t.bvh:2:6: expected a joint name after ROOT, found '{'"},
      {"name with a brace inside", Sub(b, "JOINT Head", "JOINT He{ad"),
       "t.bvh:10:11: expected a joint name, found '{'"},
      {"name with a control byte", Sub(b, "JOINT Head", "JOINT He\x01" "ad"),
       "t.bvh:10:11: expected a joint name, found binary data (byte 0x01)"},
      // MOTION header.
      {"missing MOTION", CutBefore(b, "MOTION"),
       "t.bvh:21:1: expected 'ROOT' or 'MOTION', found end of file"},
      {"misspelt MOTION", Sub(b, "MOTION", "MOTOIN"),
       "t.bvh:21:1: expected 'ROOT' or 'MOTION', found 'MOTOIN'"},
      {"missing Frames", Sub(b, "Frames: 3\n", ""),
       "t.bvh:22:1: expected 'Frames:', found 'Frame'"},
      {"Frames without a colon", Sub(b, "Frames: 3", "Frames 3"),
       "t.bvh:22:1: expected 'Frames:', found 'Frames'"},
      {"Frames: nothing", Sub(b, "Frames: 3", "Frames:"),
       "t.bvh:22:8: expected the number of frames, found end of line"},
      {"Frames: -5", Sub(b, "Frames: 3", "Frames: -5"),
       "t.bvh:22:9: expected a non-negative whole number of frames, found '-5'"},
      {"Frames: 1.5", Sub(b, "Frames: 3", "Frames: 1.5"),
       "t.bvh:22:9: expected a whole number of frames, found '1.5'"},
      {"Frames: abc", Sub(b, "Frames: 3", "Frames: abc"),
       "t.bvh:22:9: expected the number of frames, found 'abc'"},
      {"Frames: 3abc", Sub(b, "Frames: 3", "Frames: 3abc"),
       "t.bvh:22:9: expected the number of frames, found '3abc'"},
      {"Frames: 3 x", Sub(b, "Frames: 3", "Frames: 3 x"),
       "t.bvh:22:11: expected the end of the line after the frame count, found 'x'"},
      {"Frames: 0", Sub(b, "Frames: 3", "Frames: 0"),
       "t.bvh:22:9: expected at least 1 frame, found 0"},
      {"Frames: 2^40", Sub(b, "Frames: 3", "Frames: 1099511627776"),
       "t.bvh:22:9: expected a frame count that fits the file: 1099511627776 frames of 12 "
       "values cannot fit in the 102 bytes that follow"},
      {"Frames: 2^64 (would wrap 64-bit)", Sub(b, "Frames: 3", "Frames: 18446744073709551616"),
       "t.bvh:22:9: expected a frame count that fits the file, found '18446744073709551616' "
       "(too large)"},
      {"Frames: 10^23 (would wrap 64-bit)", Sub(b, "Frames: 3", "Frames: 99999999999999999999999"),
       "t.bvh:22:9: expected a frame count that fits the file, found '99999999999999999999999' "
       "(too large)"},
      {"Frames: 2^32+1 (would wrap 32-bit) with too few bytes", Sub(b, "Frames: 3", "Frames: 4294967297"),
       "t.bvh:22:9: expected a frame count that fits the file: 4294967297 frames of 12 values "
       "cannot fit in the 102 bytes that follow"},
      {"missing Frame Time", Sub(b, "Frame Time: 0.0333333\n", ""),
       "t.bvh:23:1: expected 'Frame Time:', found '1'"},
      {"FrameTime without a space", Sub(b, "Frame Time:", "FrameTime:"),
       "t.bvh:23:1: expected 'Frame Time:', found 'FrameTime:'"},
      {"Frame Time 0", Sub(b, "Frame Time: 0.0333333", "Frame Time: 0"),
       "t.bvh:23:13: expected a positive, finite frame time in seconds, found '0'"},
      {"Frame Time negative", Sub(b, "Frame Time: 0.0333333", "Frame Time: -0.0333333"),
       "t.bvh:23:13: expected a positive, finite frame time in seconds, found '-0.0333333'"},
      {"Frame Time nan", Sub(b, "Frame Time: 0.0333333", "Frame Time: nan"),
       "t.bvh:23:13: expected a positive, finite frame time in seconds, found 'nan'"},
      {"Frame Time inf", Sub(b, "Frame Time: 0.0333333", "Frame Time: inf"),
       "t.bvh:23:13: expected a positive, finite frame time in seconds, found 'inf'"},
      {"Frame Time 1e400", Sub(b, "Frame Time: 0.0333333", "Frame Time: 1e400"),
       "t.bvh:23:13: expected a positive, finite frame time in seconds, found '1e400' (out of "
       "range)"},
      {"Frame Time non-numeric", Sub(b, "Frame Time: 0.0333333", "Frame Time: fast"),
       "t.bvh:23:13: expected the frame time in seconds, found 'fast'"},
      {"Frame Time above 60 s", Sub(b, "Frame Time: 0.0333333", "Frame Time: 61"),
       "t.bvh:23:13: expected a frame time of at most 60 s, found '61'"},
      {"Frame Time with trailing text", Sub(b, "Frame Time: 0.0333333", "Frame Time: 0.0333333 s"),
       "t.bvh:23:23: expected the end of the line after the frame time, found 's'"},
      {"no channels at all", "HIERARCHY\nROOT A\n{\n\tOFFSET 0 0 0\n\tCHANNELS 0\n}\nMOTION\n"
                             "Frames: 1\nFrame Time: 0.1\n\n",
       "t.bvh:7:1: expected at least one channel in the hierarchy, found none"},
      // MOTION rows.
      {"fewer rows than Frames", Sub(b, "Frames: 3", "Frames: 4"),
       "t.bvh:27:1: unexpected end of file: expected 4 frames (Frames: at line 22), found 3"},
      {"more rows than Frames", Sub(b, "Frames: 3", "Frames: 2"),
       "t.bvh:26:1: expected the end of the file after 2 frames (Frames: at line 22), found '2'"},
      {"a row with too few values", Sub(b, row2, "1.5 2 3 11 21 31 1 2 3 4 5\n"),
       "t.bvh:25:27: expected 12 values in frame 2, found 11"},
      {"a row with too many values", Sub(b, row2, "1.5 2 3 11 21 31 1 2 3 4 5 6 7\n"),
       "t.bvh:25:30: expected 12 values in frame 2, found more"},
      {"a row split over two lines", Sub(b, row2, "1.5 2 3 11 21 31\n1 2 3 4 5 6\n"),
       "t.bvh:25:17: expected 12 values in frame 2, found 6"},
      {"two rows merged on one line", Sub(b, "4 5 6\n2 2.5", "4 5 6 2 2.5"),
       "t.bvh:25:30: expected 12 values in frame 2, found more"},
      {"the last row cut short at EOF", Sub(b, "-4 -5 0.00001\n", "-4"),
       "t.bvh:26:29: expected 12 values in frame 3, found 10"},
      {"a non-numeric value", Sub(b, row2, "1.5 2 3 11 abc 31 1 2 3 4 5 6\n"),
       "t.bvh:25:12: expected a number (value 5 of frame 2), found 'abc'"},
      {"1.0abc", Sub(b, row2, "1.5 2 3 11 1.0abc 31 1 2 3 4 5 6\n"),
       "t.bvh:25:12: expected a number (value 5 of frame 2), found '1.0abc'"},
      {"1,5 (decimal comma)", Sub(b, row2, "1,5 2 3 11 21 31 1 2 3 4 5 6\n"),
       "t.bvh:25:1: expected a number (value 1 of frame 2), found '1,5'"},
      {"++1", Sub(b, row2, "++1 2 3 11 21 31 1 2 3 4 5 6\n"),
       "t.bvh:25:1: expected a number (value 1 of frame 2), found '++1'"},
      {"+-1", Sub(b, row2, "+-1 2 3 11 21 31 1 2 3 4 5 6\n"),
       "t.bvh:25:1: expected a number (value 1 of frame 2), found '+-1'"},
      {"nan", Sub(b, row2, "1.5 2 3 11 nan 31 1 2 3 4 5 6\n"),
       "t.bvh:25:12: expected a finite number (value 5 of frame 2), found 'nan'"},
      {"inf", Sub(b, row2, "1.5 2 3 11 inf 31 1 2 3 4 5 6\n"),
       "t.bvh:25:12: expected a finite number (value 5 of frame 2), found 'inf'"},
      {"-inf", Sub(b, row2, "1.5 2 3 11 -inf 31 1 2 3 4 5 6\n"),
       "t.bvh:25:12: expected a finite number (value 5 of frame 2), found '-inf'"},
      {"1e400 (out of range)", Sub(b, row2, "1.5 2 3 11 1e400 31 1 2 3 4 5 6\n"),
       "t.bvh:25:12: expected a finite number (value 5 of frame 2), found '1e400' (out of "
       "range)"},
      {"-1e400 (out of range)", Sub(b, row2, "1.5 2 3 11 -1e400 31 1 2 3 4 5 6\n"),
       "t.bvh:25:12: expected a finite number (value 5 of frame 2), found '-1e400' (out of "
       "range)"},
      {"NUL byte in a row", Sub(b, row2, std::string("1.5 2 3 11 \0 31 1 2 3 4 5 6\n", 29)),
       "t.bvh:25:12: expected a number (value 5 of frame 2), found binary data (byte 0x00)"},
      {"trailing garbage after the motion", b + "\nxyz\n",
       "t.bvh:28:1: expected the end of the file after 3 frames (Frames: at line 22), found "
       "'xyz'"},
      {"trailing NUL bytes after the motion", b + std::string("\0\0", 2),
       "t.bvh:27:1: expected the end of the file after 3 frames (Frames: at line 22), found "
       "binary data (byte 0x00)"},
      // Locations stay exact with other line ends.
      {"CRLF: a row with too few values",
       SubAll(Sub(b, row2, "1.5 2 3 11 21 31 1 2 3 4 5\n"), "\n", "\r\n"),
       "t.bvh:25:27: expected 12 values in frame 2, found 11"},
      {"lone CR: a non-numeric value",
       SubAll(Sub(b, row2, "1.5 2 3 11 abc 31 1 2 3 4 5 6\n"), "\n", "\r"),
       "t.bvh:25:12: expected a number (value 5 of frame 2), found 'abc'"},
      {"CRLF: duplicate joint names", SubAll(Sub(b, "JOINT Head", "JOINT Spine"), "\n", "\r\n"),
       "t.bvh:10:9: duplicate joint name 'Spine' (first defined at line 6)"},
      {"BOM: missing HIERARCHY", "\xEF\xBB\xBF" + Sub(b, "HIERARCHY\n", ""),
       "t.bvh:1:1: expected 'HIERARCHY', found 'ROOT'"},
      {"a blank line instead of a row", Sub(b, rows, "\n"),
       "t.bvh:27:1: unexpected end of file: expected 3 frames (Frames: at line 22), found 2"},
  };
}

TEST(BvhReader, RejectsEachMalformedVariantWithItsExactMessage) {
  const std::vector<BadCase> cases = BadCases();
  ASSERT_GE(cases.size(), 60u);
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.name);
    EXPECT_EQ(ErrorOf(c.text), c.message);
  }
}

// The table's messages point where they say: the reported column lands on the token quoted.
TEST(BvhReader, ReportedLocationIsThatOfTheQuotedToken) {
  std::size_t checked = 0;
  for (const BadCase& c : BadCases()) {
    SCOPED_TRACE(c.name);
    const std::string& m = c.message;
    const std::size_t q1 = m.rfind("found '");
    if (q1 == std::string::npos || m.find(" frames (Frames:") != std::string::npos) continue;
    const std::size_t q2 = m.find('\'', q1 + 7);
    std::string token = m.substr(q1 + 7, q2 - q1 - 7);
    if (token.size() > 3 && token.ends_with("...")) token.resize(token.size() - 3);
    // Parse "t.bvh:L:C:".
    const std::size_t c1 = m.find(':');
    const std::size_t c2 = m.find(':', c1 + 1);
    const std::size_t c3 = m.find(':', c2 + 1);
    const std::size_t line = std::stoul(m.substr(c1 + 1, c2 - c1 - 1));
    const std::size_t column = std::stoul(m.substr(c2 + 1, c3 - c2 - 1));
    std::string_view text = c.text;
    if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
    // Find the byte offset of (line, column) by walking lines as PositionOf counts them.
    std::size_t offset = 0;
    for (std::size_t l = 1; l < line && offset < text.size(); ++offset) {
      if (text[offset] == '\r' && offset + 1 < text.size() && text[offset + 1] == '\n') ++offset;
      if (text[offset] == '\n' || text[offset] == '\r') ++l;
    }
    offset += column - 1;
    ASSERT_LE(offset, text.size());
    EXPECT_EQ(text.substr(offset, token.size()), token);
    const TextPosition pos = PositionOf(text, offset);
    EXPECT_EQ(pos.line, line);
    EXPECT_EQ(pos.column, column);
    ++checked;
  }
  EXPECT_GE(checked, 50u);
}

TEST(BvhReader, HugeFrameCountsFailAtOnceWithoutAllocating) {
  for (const char* count : {"1099511627776", "4294967297", "18446744073709551615",
                            "18446744073709551616", "99999999999999999999999"}) {
    SCOPED_TRACE(count);
    const std::string text = Sub(kClean, "Frames: 3", std::string("Frames: ") + count);
    BvhFile f;
    const auto start = std::chrono::steady_clock::now();
    const Status s = ParseBvh(text, "t.bvh", &f);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_FALSE(s.ok());
    EXPECT_EQ(s.kind(), ErrorKind::kBadInput);
    EXPECT_LT(seconds, 0.1);
    EXPECT_EQ(f.motion.capacity(), 0u) << "motion was allocated before the count was checked";
    EXPECT_EQ(s.ExitCode(), 3);
  }
}

TEST(BvhReader, FrameCountBoundIsNotTooTight) {
  // Single-character values: the tightest real rows, "1 1 ... 1\n". The bound must admit them.
  std::string text = "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation "
                     "Zrotation\n}\nMOTION\nFrames: 4\nFrame Time: 0.5\n";
  for (int f = 0; f < 4; ++f) text += "1 2 3\n";
  BvhFile file;
  EXPECT_EQ(Parse(text, &file), "OK");
  // Without the last line end too.
  text.pop_back();
  EXPECT_EQ(Parse(text, &file), "OK");
  EXPECT_EQ(file.frame_count, 4u);
  EXPECT_EQ(file.row(3)[2], 3.0);
}

TEST(BvhReader, LimitsBoundJointsAndNames) {
  BvhLimits limits;
  limits.max_joints = 2;
  BvhFile f;
  Status s = ParseBvh(kClean, "t.bvh", &f, limits);
  EXPECT_EQ(s.message(), "t.bvh:10:3: expected at most 2 joints, found more");
  limits = {};
  limits.max_name_bytes = 4;
  s = ParseBvh(kClean, "t.bvh", &f, limits);
  EXPECT_EQ(s.message(), "t.bvh:6:8: expected a joint name of at most 4 bytes, found 5");
  limits.max_name_bytes = 5;
  EXPECT_TRUE(ParseBvh(kClean, "t.bvh", &f, limits).ok());
}

// ---- accepted variants: exactly the same BvhFile --------------------------------------

struct GoodCase {
  const char* name;
  std::string text;
};

std::vector<GoodCase> EquivalentCases() {
  const std::string& b = kClean;
  auto lines_with_suffix = [](const std::string& text, std::string_view prefix_of_line,
                              std::string_view suffix, bool rows) {
    // Appends `suffix` to every line that starts with prefix_of_line (after indentation) or,
    // with `rows`, to every MOTION row.
    std::string out;
    std::size_t pos = 0;
    bool in_rows = false;
    while (pos < text.size()) {
      const std::size_t eol = text.find('\n', pos);
      std::string line = text.substr(pos, eol - pos);
      const std::size_t first = line.find_first_not_of('\t');
      const bool match = line.compare(first, prefix_of_line.size(), prefix_of_line) == 0;
      if ((match && !prefix_of_line.empty()) || (rows && in_rows)) line += suffix;
      if (line.rfind("Frame Time:", 0) == 0) in_rows = true;
      out += line + "\n";
      pos = eol + 1;
    }
    return out;
  };
  return {
      {"CRLF line ends", SubAll(b, "\n", "\r\n")},
      {"lone CR line ends", SubAll(b, "\n", "\r")},
      {"mixed line ends", Sub(Sub(SubAll(b, "}\n", "}\r\n"), "Frames: 3\n", "Frames: 3\r"),
                              "0 0 0\n", "0 0 0\r\n")},
      {"UTF-8 BOM", "\xEF\xBB\xBF" + b},
      {"UTF-8 BOM and CRLF", "\xEF\xBB\xBF" + SubAll(b, "\n", "\r\n")},
      {"tabs instead of spaces", SubAll(b, " ", "\t")},
      {"spaces instead of tabs", SubAll(b, "\t", "  ")},
      {"several spaces between values", SubAll(b, " ", "   ")},
      {"Frames:3 without space", Sub(b, "Frames: 3", "Frames:3")},
      {"Frames :  3 and Frame  Time :", Sub(Sub(b, "Frames: 3", "Frames :  3"), "Frame Time:",
                                          "Frame  Time :")},
      {"Frames: 03", Sub(b, "Frames: 3", "Frames: 03")},
      {"trailing spaces after CHANNELS", lines_with_suffix(b, "CHANNELS", "  ", false)},
      {"trailing tab after CHANNELS and spaces after rows",
       lines_with_suffix(lines_with_suffix(b, "CHANNELS", "\t", false), "", " \t ", true)},
      {"trailing spaces after every line", lines_with_suffix(b, "", " ", true)},
      {"trailing spaces after Frames and Frame Time",
       Sub(Sub(b, "Frames: 3", "Frames: 3  "), "0.0333333\n", "0.0333333 \t\n")},
      {"numbers in other spellings",
       RespellNumbers(b,
                      [](const std::string& t) -> std::string {
                        if (t == "0.00001") return "1e-05";
                        if (t == "3") return "+3.0";
                        if (t == "0.5") return ".5";
                        if (t == "-0.5") return "-.5";
                        if (t == "0") return "0e0";
                        if (t == "10") return "1E1";
                        if (t == "2") return "2.000";
                        if (t == "1.5") return "+1.50";
                        return t;
                      })},
      {"frame time as .0333333", Sub(b, "0.0333333", ".0333333")},
      {"frame time as 3.33333e-2", Sub(b, "0.0333333", "3.33333e-2")},
      {"blank lines between rows and at the end",
       Sub(Sub(b, "4 5 6\n", "4 5 6\n\n \n\t\n"), "-5 0.00001\n", "-5 0.00001\n\n\n")},
      {"blank lines with CRLF in the motion",
       SubAll(Sub(b, "4 5 6\n", "4 5 6\n\n"), "\n", "\r\n") + "\r\n\r\n"},
      {"blank line between Frame Time and the first row",
       Sub(b, "0.0333333\n", "0.0333333\n\n")},
      {"no line end after the last row", b.substr(0, b.size() - 1)},
      {"lowercase channel names", SubAll(SubAll(SubAll(SubAll(SubAll(SubAll(b, "Xposition", "xposition"),
                                          "Yposition", "yposition"), "Zposition", "zposition"),
                                          "Xrotation", "xrotation"), "Yrotation", "yrotation"),
                                          "Zrotation", "ZROTATION")},
      {"lowercase keywords", SubAll(SubAll(SubAll(SubAll(SubAll(SubAll(SubAll(SubAll(b,
          "HIERARCHY", "hierarchy"), "ROOT", "root"), "JOINT", "joint"), "OFFSET", "offset"),
          "CHANNELS", "channels"), "End Site", "end site"), "MOTION", "motion"),
          "Frame", "frame")},
      {"brace on the line of the name",
       Sub(Sub(b, "ROOT Hips\n{\n", "ROOT Hips {\n\n"), "\tJOINT Spine\n\t{\n", "\tJOINT Spine\t{\n\n")},
      {"brace on the line of the name without space",
       Sub(b, "ROOT Hips\n{\n", "ROOT Hips{\n\n")},
      {"End Site and its brace on one line",
       Sub(b, "End Site\n\t\t\t{\n", "End Site {\n\n")},
      {"End Site block on one line",
       Sub(b, "End Site\n\t\t\t{\n\t\t\t\tOFFSET 0 2 0.5\n\t\t\t}\n",
           "End Site { OFFSET 0 2 0.5 }\n\n\n\n")},
      {"closing braces on one line",
       Sub(b, "\t\t}\n\t}\n}\n", "\t\t} } }\n\n\n")},
  };
}

TEST(BvhReader, AcceptedVariantsParseToExactlyTheCleanFile) {
  const BvhFile expected = CleanFile();
  for (const GoodCase& c : EquivalentCases()) {
    SCOPED_TRACE(c.name);
    BvhFile f;
    ASSERT_EQ(Parse(c.text, &f), "OK");
    ExpectSameFile(f, expected);
  }
}

TEST(BvhReader, NumberSpellingVariantReallyChangedTheText) {
  // Guards the fixture: the respelt text differs from kClean where intended.
  const std::string respelt = RespellNumbers(kClean, [](const std::string& t) -> std::string {
    return t == "0.00001" ? "1e-05" : t == "-0.5" ? "-.5" : t;
  });
  EXPECT_NE(respelt.find("OFFSET 0 10 1e-05"), std::string::npos);
  EXPECT_NE(respelt.find("0.5 -.5 3 0 0 0"), std::string::npos);
  EXPECT_NE(respelt.find("CHANNELS 3 Zrotation"), std::string::npos);  // counts untouched
  EXPECT_NE(respelt.find("Frames: 3\n"), std::string::npos);
}

TEST(BvhReader, JointNameWithSpaces) {
  for (const char* spelling : {"JOINT Bip01 L Thigh", "JOINT   Bip01 L Thigh  ",
                               "JOINT Bip01 L Thigh {"}) {
    SCOPED_TRACE(spelling);
    std::string text = Sub(kClean, "JOINT Spine", spelling);
    if (std::string_view(spelling).ends_with("{")) text = Sub(text, "{\n\t\tOFFSET 0 10", "\n\t\tOFFSET 0 10");
    BvhFile f;
    ASSERT_EQ(Parse(text, &f), "OK");
    BvhFile expected = CleanFile();
    expected.joints[1].name = "Bip01 L Thigh";
    ExpectSameFile(f, expected);
  }
  // A name with spaces round-trips through the writer.
  BvhFile f;
  ASSERT_EQ(Parse(Sub(kClean, "JOINT Head", "JOINT Bip01 Head"), &f), "OK");
  BvhFile back;
  ASSERT_EQ(Parse(WriteBvh(f), &back), "OK");
  EXPECT_EQ(back.joints[2].name, "Bip01 Head");
}

TEST(BvhReader, JointWithoutEndSite) {
  const std::string text =
      Sub(kClean, "\t\t\tEnd Site\n\t\t\t{\n\t\t\t\tOFFSET 0 2 0.5\n\t\t\t}\n", "");
  BvhFile f;
  ASSERT_EQ(Parse(text, &f), "OK");
  BvhFile expected = CleanFile();
  expected.joints[2].has_end_site = false;
  expected.joints[2].end_site = {};
  ExpectSameFile(f, expected, /*compare_lines=*/true);
  EXPECT_FALSE(f.joints[2].has_end_site);
}

TEST(BvhReader, JointWithoutChannelsLine) {
  // No CHANNELS line at all: the joint has 0 channels (the rows must then be narrower).
  std::string text = Sub(kClean, "\t\t\tCHANNELS 3 Xrotation Yrotation Zrotation\n", "");
  text = Sub(text, " 0.5 -0.5 3 0 0 0\n", " 0.5 -0.5 3\n");
  text = Sub(text, " 1 2 3 4 5 6\n", " 1 2 3\n");
  text = Sub(text, " -1 -2 -3 -4 -5 0.00001\n", " -1 -2 -3\n");
  BvhFile f;
  ASSERT_EQ(Parse(text, &f), "OK");
  EXPECT_EQ(f.joints[2].channel_count, 0u);
  EXPECT_EQ(f.joints[2].first_channel, 9u);
  EXPECT_EQ(f.channel_count, 9u);
  EXPECT_EQ(f.row(2)[8], -3.0);
}

// ---- channel layouts --------------------------------------------------------------------

TEST(BvhReader, AnyChannelOrderPerJoint) {
  const std::vector<std::vector<std::string>> orders = {
      {"Xrotation", "Yrotation", "Zrotation"}, {"Xrotation", "Zrotation", "Yrotation"},
      {"Yrotation", "Xrotation", "Zrotation"}, {"Yrotation", "Zrotation", "Xrotation"},
      {"Zrotation", "Xrotation", "Yrotation"}, {"Zrotation", "Yrotation", "Xrotation"},
      {"Yrotation", "Zposition", "Xrotation", "Xposition"},
      {"Zrotation", "Yposition", "Xposition", "Yrotation", "Zposition", "Xrotation"},
  };
  for (const auto& order : orders) {
    std::string list;
    for (const std::string& name : order) list += " " + name;
    SCOPED_TRACE(list);
    const std::string text = Sub(kClean, "CHANNELS 3 Zrotation Xrotation Yrotation",
                                 "CHANNELS " + std::to_string(order.size()) + list);
    std::string rows_fixed = text;
    // Widen the rows: Spine's columns are 6, 7, 8 (after the root's 6); extra values follow.
    const std::size_t extra = order.size() - 3;
    std::string pad;
    for (std::size_t i = 0; i < extra; ++i) pad += " 7";
    rows_fixed = Sub(rows_fixed, "30 0.5 -0.5 3", "30 0.5 -0.5 3" + pad);
    rows_fixed = Sub(rows_fixed, "31 1 2 3", "31 1 2 3" + pad);
    rows_fixed = Sub(rows_fixed, "32 -1 -2 -3", "32 -1 -2 -3" + pad);
    BvhFile f;
    ASSERT_EQ(Parse(rows_fixed, &f), "OK");
    const BvhJoint& spine = f.joints[1];
    ASSERT_EQ(spine.channel_count, order.size());
    for (std::size_t c = 0; c < order.size(); ++c) EXPECT_EQ(ChannelName(spine.channels[c]), order[c]);
    EXPECT_EQ(spine.first_channel, 6u);
    EXPECT_EQ(f.joints[2].first_channel, 6u + order.size());
    EXPECT_EQ(f.channel_count, 9u + order.size());
    // Spine's values and Head's after them, shifted by the extra channels.
    EXPECT_EQ(f.row(1)[6], 1.0);
    EXPECT_EQ(f.row(2)[8], -3.0);
    EXPECT_EQ(f.row(1)[f.joints[2].first_channel], 4.0);
    EXPECT_EQ(f.row(2)[f.joints[2].first_channel + 2], 0.00001);
  }
}

TEST(BvhReader, SixChannelsOnANonRootJointAndZeroChannelJoint) {
  std::string text = Sub(kClean, "CHANNELS 3 Zrotation Xrotation Yrotation",
                         "CHANNELS 6 Zposition Yposition Xposition Yrotation Xrotation Zrotation");
  text = Sub(text, "CHANNELS 3 Xrotation Yrotation Zrotation", "CHANNELS 0");
  text = Sub(text, "1 2 3 10 20 30 0.5 -0.5 3 0 0 0\n", "1 2 3 10 20 30 100 200 300 0.5 -0.5 3\n");
  text = Sub(text, "1.5 2 3 11 21 31 1 2 3 4 5 6\n", "1.5 2 3 11 21 31 101 201 301 1 2 3\n");
  text = Sub(text, "2 2.5 3 12 22 32 -1 -2 -3 -4 -5 0.00001\n", "2 2.5 3 12 22 32 102 202 302 -1 -2 -3\n");
  BvhFile f;
  ASSERT_EQ(Parse(text, &f), "OK");
  ASSERT_EQ(f.joints.size(), 3u);
  EXPECT_EQ(f.joints[1].channel_count, 6u);
  EXPECT_EQ(f.joints[1].channels[0], C::kZposition);
  EXPECT_EQ(f.joints[1].channels[2], C::kXposition);
  EXPECT_EQ(f.joints[1].channels[5], C::kZrotation);
  EXPECT_EQ(f.joints[1].first_channel, 6u);
  EXPECT_EQ(f.joints[2].channel_count, 0u);
  EXPECT_EQ(f.joints[2].first_channel, 12u);
  EXPECT_EQ(f.channel_count, 12u);
  EXPECT_EQ(f.row(1)[5], 31.0);
  EXPECT_EQ(f.row(1)[6], 101.0);  // Spine's Zposition
  EXPECT_EQ(f.row(2)[8], 302.0);
  EXPECT_EQ(f.row(2)[9], -1.0);   // Spine's Yrotation
  EXPECT_EQ(f.row(2)[11], -3.0);
}

TEST(BvhReader, SeveralRoots) {
  const std::string text =
      "HIERARCHY\n"
      "ROOT A\n{\n\tOFFSET 1 2 3\n\tCHANNELS 3 Xposition Yposition Zposition\n"
      "\tJOINT A1\n\t{\n\t\tOFFSET 0 1 0\n\t\tCHANNELS 1 Zrotation\n"
      "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 1 0\n\t\t}\n\t}\n}\n"
      "ROOT B\n{\n\tOFFSET 4 5 6\n\tCHANNELS 2 Yrotation Xrotation\n"
      "\tJOINT B1\n\t{\n\t\tOFFSET 0 0 1\n\t\tCHANNELS 0\n\t}\n"
      "\tJOINT B2\n\t{\n\t\tOFFSET 0 0 2\n\t\tCHANNELS 1 Xrotation\n\t}\n}\n"
      "ROOT C\n{\n\tOFFSET 0 0 0\n\tCHANNELS 1 Yposition\n}\n"
      "MOTION\nFrames: 2\nFrame Time: 0.01\n"
      "1 2 3 4 5 6 7 8\n"
      "11 12 13 14 15 16 17 18\n";
  BvhFile f;
  ASSERT_EQ(Parse(text, &f), "OK");
  ASSERT_EQ(f.joints.size(), 6u);
  const std::vector<std::string> names = {"A", "A1", "B", "B1", "B2", "C"};
  const std::vector<int> parents = {-1, 0, -1, 2, 2, -1};
  const std::vector<unsigned> first = {0, 3, 4, 6, 6, 7};
  const std::vector<unsigned> count = {3, 1, 2, 0, 1, 1};
  for (std::size_t j = 0; j < 6; ++j) {
    SCOPED_TRACE(names[j]);
    EXPECT_EQ(f.joints[j].name, names[j]);
    EXPECT_EQ(f.joints[j].parent, parents[j]);
    EXPECT_EQ(f.joints[j].first_channel, first[j]);
    EXPECT_EQ(f.joints[j].channel_count, count[j]);
  }
  EXPECT_EQ(f.joints[2].offset, (std::array<double, 3>{4, 5, 6}));
  EXPECT_EQ(f.channel_count, 8u);
  // Motion columns follow the roots in file order: B's Xrotation is column 5, C's Yposition 7.
  EXPECT_EQ(f.row(0)[f.joints[2].first_channel + 1], 6.0);
  EXPECT_EQ(f.row(1)[f.joints[5].first_channel], 18.0);
  // Names stay unique across roots.
  EXPECT_EQ(ErrorOf(Sub(text, "ROOT C", "ROOT A1")),
            "t.bvh:31:6: duplicate joint name 'A1' (first defined at line 6)");
  // And the writer keeps all roots.
  BvhFile back;
  ASSERT_EQ(Parse(WriteBvh(f), &back), "OK");
  ExpectSameFile(back, f, /*compare_lines=*/false);
}

// ---- round trips ------------------------------------------------------------------------

void ExpectRoundTrip(const BvhFile& original) {
  const std::string text = WriteBvh(original);
  BvhFile back;
  ASSERT_EQ(Parse(text, &back, "written.bvh"), "OK");
  ExpectSameFile(back, original, /*compare_lines=*/false);
  // Writing again gives the same bytes (the writer is a function of the structure only).
  EXPECT_EQ(WriteBvh(back), text);
}

TEST(BvhRoundTrip, CorpusFilesReadWriteParseIdentically) {
  BvhReader reader;
  for (const std::string& path : CorpusFiles()) {
    SCOPED_TRACE(path);
    BvhFile f;
    const Status s = reader.Read(path, &f);
    ASSERT_TRUE(s.ok()) << s.message();
    ASSERT_GT(f.frame_count, 0u);
    ExpectRoundTrip(f);
  }
}

TEST(BvhRoundTrip, SyntheticFiles) {
  std::vector<std::string> texts = {kClean};
  for (const GoodCase& c : EquivalentCases()) texts.push_back(c.text);
  // Values that are hard to print: -0, subnormals, long fractions, large magnitudes.
  texts.push_back(Sub(kClean, "1 2 3 10 20 30 0.5 -0.5 3 0 0 0",
                      "-0 4.9e-324 0.1 0.30000000000000004 1e300 -1.7976931348623157e308 "
                      "0.0083333 123456789.123456789 -2.2250738585072014e-308 1e-7 3 7"));
  for (const std::string& text : texts) {
    BvhFile f;
    ASSERT_EQ(Parse(text, &f), "OK");
    ExpectRoundTrip(f);
  }
}

TEST(BvhRoundTrip, WriteBvhFileWritesAtomically) {
  ScratchDir dir;
  ASSERT_FALSE(dir.path().empty());
  BvhFile f;
  ASSERT_EQ(Parse(kClean, &f), "OK");
  const std::string path = dir.path() + "/out.bvh";
  ASSERT_TRUE(WriteBvhFile(f, path).ok());
  BvhReader reader;
  BvhFile back;
  ASSERT_TRUE(reader.Read(path, &back).ok());
  ExpectSameFile(back, f, false);
  // Only the file itself is left: no temporary.
  std::size_t entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 1u);
  // Into a missing directory: an I/O error naming the temporary path.
  const Status s = WriteBvhFile(f, dir.path() + "/missing/out.bvh");
  EXPECT_EQ(s.kind(), ErrorKind::kIo);
  EXPECT_NE(s.message().find(dir.path() + "/missing/out.bvh.tmp-"), std::string::npos)
      << s.message();
}

// ---- BvhReader --------------------------------------------------------------------------

TEST(BvhReaderFile, ReusesItsBufferAcrossFiles) {
  ScratchDir dir;
  ASSERT_FALSE(dir.path().empty());
  const std::string small = dir.Write("small.bvh", kClean);
  BvhReader reader;
  BvhFile big;
  ASSERT_TRUE(reader.Read(CorpusPath("cmu/01_01.bvh"), &big).ok());
  const std::size_t big_bytes = reader.last_file_bytes();
  EXPECT_GT(big_bytes, 1000000u);
  EXPECT_EQ(big.frame_count, 2752u);
  EXPECT_EQ(big.joints.size(), 31u);

  // The same BvhFile reused for the small file: nothing of the big file may remain.
  BvhFile reused = big;
  ASSERT_TRUE(reader.Read(small, &reused).ok());
  EXPECT_EQ(reader.last_file_bytes(), kClean.size());
  ExpectSameFile(reused, CleanFile());

  // Then the big one again, then a bad one, then the small one.
  BvhFile again;
  ASSERT_TRUE(reader.Read(CorpusPath("cmu/01_01.bvh"), &again).ok());
  ExpectSameFile(again, big);
  const std::string bad = dir.Write("bad.bvh", Sub(kClean, "Frames: 3", "Frames: 4"));
  const Status s = reader.Read(bad, &again);
  EXPECT_EQ(s.message(),
            bad + ":27:1: unexpected end of file: expected 4 frames (Frames: at line 22), found 3");
  ASSERT_TRUE(reader.Read(small, &again).ok());
  ExpectSameFile(again, CleanFile());
}

TEST(BvhReaderFile, MissingFileAndDirectory) {
  ScratchDir dir;
  BvhReader reader;
  BvhFile f;
  const std::string missing = dir.path() + "/nope.bvh";
  Status s = reader.Read(missing, &f);
  EXPECT_EQ(s.kind(), ErrorKind::kBadInput);
  EXPECT_EQ(s.message(), missing + ": cannot open: No such file or directory");
  EXPECT_EQ(s.ExitCode(), 3);
  EXPECT_EQ(reader.last_file_bytes(), 0u);
  s = reader.Read(dir.path(), &f);
  EXPECT_EQ(s.kind(), ErrorKind::kBadInput);
  EXPECT_EQ(s.message(), dir.path() + ": is a directory, expected a file");
  const std::string empty = dir.Write("empty.bvh", "");
  s = reader.Read(empty, &f);
  EXPECT_EQ(s.message(), empty + ":1:1: empty file, expected 'HIERARCHY'");
}

// ---- Status and PositionOf --------------------------------------------------------------

TEST(Status, AtFormatsSourceLineColumnAndExitCodes) {
  const Status s = Status::At(ErrorKind::kBadInput, "a/b.bvh", 12, 7, "expected x");
  EXPECT_EQ(s.message(), "a/b.bvh:12:7: expected x");
  EXPECT_FALSE(s.ok());
  EXPECT_TRUE(Status::Ok().ok());
  EXPECT_EQ(Status::Ok().ExitCode(), 0);
  EXPECT_EQ(Status::Error(ErrorKind::kConfig, "c").ExitCode(), 2);
  EXPECT_EQ(Status::Error(ErrorKind::kBadInput, "c").ExitCode(), 3);
  EXPECT_EQ(Status::Error(ErrorKind::kIo, "c").ExitCode(), 3);
  EXPECT_EQ(Status::Error(ErrorKind::kInternal, "c").ExitCode(), 4);
}

TEST(Status, PositionOf) {
  struct Case {
    std::string text;
    std::size_t offset, line, column;
  };
  const std::vector<Case> cases = {
      {"", 0, 1, 1},
      {"abc", 0, 1, 1},
      {"abc", 2, 1, 3},
      {"abc", 3, 1, 4},          // one past the end
      {"abc", 99, 1, 4},         // clamped to the end
      {"ab\ncd", 2, 1, 3},       // the '\n' itself is on line 1
      {"ab\ncd", 3, 2, 1},
      {"ab\ncd", 4, 2, 2},
      {"ab\r\ncd", 2, 1, 3},     // the '\r'
      {"ab\r\ncd", 3, 1, 4},     // the '\n' of "\r\n" is still line 1
      {"ab\r\ncd", 4, 2, 1},
      {"ab\rcd", 3, 2, 1},       // a lone CR ends a line
      {"\n\n\n", 3, 4, 1},
      {"\r\r\n\n", 1, 2, 1},     // CR, then CRLF, then LF: three line ends
      {"\r\r\n\n", 3, 3, 1},
      {"\r\r\n\n", 4, 4, 1},
      {"a\tb\nc", 2, 1, 3},      // a tab counts one byte
      {"\xEF\xBB\xBFx", 3, 1, 4},  // columns count bytes
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(::testing::PrintToString(c.text) + " @" + std::to_string(c.offset));
    const TextPosition p = PositionOf(c.text, c.offset);
    EXPECT_EQ(p.line, c.line);
    EXPECT_EQ(p.column, c.column);
  }
}

}  // namespace
}  // namespace mocapforge::formats
