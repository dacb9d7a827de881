// inspect/view.h: the encoders on known answers (RFC 4648 base64, int16 quantisation, file
// URLs), and the page's data for a synthetic clip decoded back as the page's script decodes it.
// The page in a real browser: tests/view/view_browser_test.py.
#include "inspect/view.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace mocapforge::inspect {
namespace {

std::string B64(const std::string& s) {
  return EncodeBase64(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()));
}

std::vector<std::uint8_t> DecodeBase64(const std::string& text) {
  std::vector<std::uint8_t> out;
  std::uint32_t word = 0;
  int bits = 0;
  for (char c : text) {
    int v = -1;
    if (c >= 'A' && c <= 'Z') v = c - 'A';
    if (c >= 'a' && c <= 'z') v = c - 'a' + 26;
    if (c >= '0' && c <= '9') v = c - '0' + 52;
    if (c == '+') v = 62;
    if (c == '/') v = 63;
    if (v < 0) continue;
    word = (word << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((word >> bits) & 0xFFu));
    }
  }
  return out;
}

// As the page's int16(): v = lo + (q + 32767) * (hi - lo) / 65534.
std::vector<double> DecodeInt16(const std::string& text, double lo, double hi) {
  const std::vector<std::uint8_t> b = DecodeBase64(text);
  std::vector<double> out;
  for (std::size_t i = 0; i + 1 < b.size(); i += 2) {
    const auto q = static_cast<std::int16_t>(static_cast<std::uint16_t>(b[i] | (b[i + 1] << 8)));
    out.push_back(lo + (q + 32767) * (hi > lo ? hi - lo : 1.0) / 65534.0);
  }
  return out;
}

TEST(ViewEncoders, Base64MatchesRfc4648) {
  EXPECT_EQ(B64(""), "");
  EXPECT_EQ(B64("f"), "Zg==");
  EXPECT_EQ(B64("fo"), "Zm8=");
  EXPECT_EQ(B64("foo"), "Zm9v");
  EXPECT_EQ(B64("foob"), "Zm9vYg==");
  EXPECT_EQ(B64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(B64("foobar"), "Zm9vYmFy");
  const std::vector<std::uint8_t> high = {0xFF, 0xFE, 0x00};
  EXPECT_EQ(EncodeBase64(high), "//4A");
}

TEST(ViewEncoders, Int16QuantisationEndsMiddleClampAndNaN) {
  const std::vector<float> v = {-2.0f, 2.0f, 0.0f, 5.0f, -9.0f, NAN};
  const std::vector<std::uint8_t> q = QuantiseInt16(v, -2.0f, 2.0f);
  ASSERT_EQ(q.size(), 12u);
  const auto at = [&](int i) {
    return static_cast<std::int16_t>(static_cast<std::uint16_t>(q[2 * i] | (q[2 * i + 1] << 8)));
  };
  EXPECT_EQ(at(0), -32767);
  EXPECT_EQ(at(1), 32767);
  EXPECT_EQ(at(2), 0);
  EXPECT_EQ(at(3), 32767);   // clamped
  EXPECT_EQ(at(4), -32767);  // clamped
  EXPECT_EQ(at(5), 0);       // NaN
}

TEST(ViewEncoders, Int16RoundTripWithinHalfAStep) {
  std::vector<float> v;
  for (int i = 0; i <= 1000; ++i) v.push_back(-3.0f + 0.0137f * static_cast<float>(i));
  const float lo = -3.0f, hi = 10.7f;
  const std::vector<double> back = DecodeInt16(EncodeBase64(QuantiseInt16(v, lo, hi)), lo, hi);
  ASSERT_EQ(back.size(), v.size());
  const double half_step = 0.5 * static_cast<double>(hi - lo) / 65534.0;
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_NEAR(back[i], v[i], half_step + 1e-6) << i;
}

TEST(ViewEncoders, FileUrlEscapesAndMakesAbsolute) {
  EXPECT_EQ(FileUrl("/tmp/a b/c~d_e-1.html"), "file:///tmp/a%20b/c~d_e-1.html");
  EXPECT_EQ(FileUrl("/r/x#y?z%.html"), "file:///r/x%23y%3Fz%25.html");
  const std::string relative = FileUrl("some/page.html");
  EXPECT_EQ(relative.rfind("file:///", 0), 0u) << relative;
  EXPECT_NE(relative.find("/some/page.html"), std::string::npos) << relative;
}

// Two joints (hips and a child) over three frames on the floor estimate, no terrain file.
ViewClip SyntheticClip() {
  ViewClip v;
  RenderClip& r = v.render;
  r.id = "synthetic";
  r.source = "</script><b>x</b>.bvh";  // must not end the data script
  r.fps = 60.0;
  r.frames = 3;
  for (int f = 0; f < 3; ++f) {
    r.root_xz.push_back({0.5 * f, -1.0});
    r.facing_xz.push_back({0.0, 1.0});
    for (int j = 0; j < 4; ++j) r.joints.push_back({0.5 * f, 0.1, -1.0});
  }
  r.contacts = {1, 0, 0, 1, 0, 0, 0, 0, 1, 1, 1, 1};
  r.gait.assign(15, 0.0f);
  r.gait[0] = 1.0f;   // stand
  r.gait[6] = 1.0f;   // walk
  r.gait[12] = 1.0f;  // jog
  r.feet_terrain_m.assign(12, 0.0);
  v.joint_names = {"Hips", "Foot"};
  v.parents = {-1, 0};
  v.side = {0, 1};
  v.contact_joints = {1, 1, 1, 1};
  for (int f = 0; f < 3; ++f) {
    v.positions.push_back(Eigen::Vector3f(0.5f * static_cast<float>(f), 1.0f, -1.0f));
    v.positions.push_back(Eigen::Vector3f(0.5f * static_cast<float>(f), 0.05f, -0.8f));
  }
  v.phase = {0.0, 0.25, 0.75};
  return v;
}

TEST(ViewData, DecodesToTheClip) {
  const ViewClip v = SyntheticClip();
  ASSERT_TRUE(v.Check().ok()) << v.Check().message();
  const nlohmann::json d = nlohmann::json::parse(ViewDataJson(v, ViewOptions{}));
  EXPECT_EQ(d["frames"], 3);
  EXPECT_EQ(d["parents"], nlohmann::json::array({-1, 0}));
  EXPECT_TRUE(d["terrain"]["map"].is_null());
  EXPECT_EQ(d["terrain"]["mode"], "floor");
  const std::vector<double> x = DecodeInt16(d["x_i16"], d["box_lo"][0], d["box_hi"][0]);
  const std::vector<double> y = DecodeInt16(d["y_i16"], d["box_lo"][1], d["box_hi"][1]);
  ASSERT_EQ(x.size(), 6u);
  ASSERT_EQ(y.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_NEAR(x[i], v.positions[i].x(), 1e-4);
    EXPECT_NEAR(y[i], v.positions[i].y(), 1e-4);
  }
  EXPECT_EQ(DecodeBase64(d["contacts_u8"]), (std::vector<std::uint8_t>{0b1001, 0, 0b1111}));
  EXPECT_EQ(DecodeBase64(d["phase_u8"]), (std::vector<std::uint8_t>{0, 64, 192}));
  ASSERT_EQ(d["gait"].size(), 1u);  // automatic labels: one band
  EXPECT_EQ(d["gait"][0]["name"], "automatic");
  EXPECT_EQ(DecodeBase64(d["gait"][0]["classes_u8"]), (std::vector<std::uint8_t>{0, 1, 2}));
  EXPECT_EQ(d["trajectory_step"], 10);
}

TEST(ViewData, AnnotatedGaitAddsTheAutomaticBand) {
  ViewClip v = SyntheticClip();
  v.gait_source = "gait-file";
  v.auto_gait.assign(15, 0.0f);
  for (int f = 0; f < 3; ++f) v.auto_gait[static_cast<std::size_t>(f * 5 + 3)] = 1.0f;  // jump
  const nlohmann::json d = nlohmann::json::parse(ViewDataJson(v, ViewOptions{}));
  ASSERT_EQ(d["gait"].size(), 2u);
  EXPECT_EQ(d["gait"][0]["name"], "gait-file");
  EXPECT_EQ(d["gait"][1]["name"], "automatic");
  EXPECT_EQ(DecodeBase64(d["gait"][1]["classes_u8"]), (std::vector<std::uint8_t>{3, 3, 3}));
}

TEST(ViewPage, DataScriptIsNotEndedByTheSourcePath) {
  const std::string page = MakeViewPage(SyntheticClip(), ViewOptions{});
  const std::string open = "<script type=\"application/json\" id=\"clip-data\">";
  const std::size_t begin = page.find(open);
  ASSERT_NE(begin, std::string::npos);
  const std::size_t end = page.find("</script>", begin);
  const nlohmann::json d = nlohmann::json::parse(page.substr(begin + open.size(), end - begin - open.size()));
  EXPECT_EQ(d["source"], "</script><b>x</b>.bvh");
  EXPECT_NE(page.find("&lt;/script&gt;&lt;b&gt;x"), std::string::npos);  // the header, escaped
  for (const char* id : {"id=\"view\"", "id=\"timeline\"", "id=\"errors\"", "id=\"status\"", "id=\"play\"",
                         "id=\"speed\"", "id=\"scrub\"", "id=\"counter\""}) {
    EXPECT_NE(page.find(id), std::string::npos) << id;
  }
  // Self-contained: nothing fetched.
  for (const char* fetch : {"http://", "https://", " src=", "<link", "<img", "<iframe", "import("}) {
    EXPECT_EQ(page.find(fetch), std::string::npos) << fetch;
  }
}

TEST(ViewData, CheckNamesWhatIsInconsistent) {
  ViewClip v = SyntheticClip();
  v.positions.pop_back();
  const Status s = v.Check();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("positions has frames * joints entries"), std::string::npos) << s.message();
  v = SyntheticClip();
  v.parents = {-1, 1};
  EXPECT_NE(v.Check().message().find("parents before children"), std::string::npos);
}

}  // namespace
}  // namespace mocapforge::inspect
