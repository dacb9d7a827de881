// Tests of `mocapforge report` (inspect/html_report.h): on the demo build the page is well-formed
// (every element closed in order, checked by /usr/bin/python3's html.parser), names every block
// and every clip, has a histogram per block, no script and no external URL; render SVGs are
// embedded as data: URIs, <clip id>.svg first; text from report.json is escaped (a clip id and a
// skip reason full of markup come back as text); report.json is found in the work directory when
// the dataset has none; and the CLI's exit codes.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "formats/config.h"
#include "inspect/html_report.h"
#include "pipeline/stages.h"
#include "tests/support/run_program.h"
#include "tests/support/temp_dir.h"

namespace mocapforge {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using ScratchDir = ::mocapforge::testing::TempDir;  // tests/support/temp_dir.h

using ::mocapforge::testing::Quote;  // tests/support/run_program.h
using ::mocapforge::testing::ReadAll;
using ::mocapforge::testing::WriteAll;

using ::mocapforge::testing::RunResult;

using ::mocapforge::testing::RunProgram;

// Parses an HTML file with Python's html.parser and prints JSON: nesting errors (an end tag that
// does not close the innermost open element, elements left open), every URL-valued attribute,
// the tag names, and the text (character references decoded).
constexpr const char* kChecker = R"PY(
import json, sys
from html.parser import HTMLParser
VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track", "wbr"}
URL_ATTRS = {"src", "href", "xlink:href", "action", "srcset", "poster", "data"}
class Checker(HTMLParser):
    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack, self.errors, self.urls, self.tags, self.text = [], [], [], set(), []
        self.doctype = False
    def handle_decl(self, decl):
        self.doctype = self.doctype or decl.lower() == "doctype html"
    def handle_starttag(self, tag, attrs):
        self.tags.add(tag)
        for k, v in attrs:
            if k in URL_ATTRS and v is not None:
                self.urls.append(v)
            if k == "style" and v is not None and "url(" in v:
                self.urls.append(v)
        if tag not in VOID:
            self.stack.append((tag, self.getpos()))
    def handle_endtag(self, tag):
        if tag in VOID:
            return
        if not self.stack:
            self.errors.append("%s: </%s> closes nothing" % (self.getpos(), tag))
        elif self.stack[-1][0] != tag:
            self.errors.append("%s: </%s> but <%s> of %s is open" % (self.getpos(), tag, self.stack[-1][0], self.stack[-1][1]))
        else:
            self.stack.pop()
    def handle_data(self, data):
        self.text.append(data)
c = Checker()
c.feed(open(sys.argv[1], encoding="utf-8").read())
c.close()
for tag, pos in c.stack:
    c.errors.append("<%s> of %s is never closed" % (tag, pos))
if not c.doctype:
    c.errors.append("no <!DOCTYPE html>")
print(json.dumps({"errors": c.errors, "urls": c.urls, "tags": sorted(c.tags), "text": "".join(c.text)}))
)PY";

struct Page {
  std::vector<std::string> errors, urls, tags;
  std::string text;
};

Page CheckPage(const std::string& html_path) {
  static const ScratchDir dir;
  const std::string script = dir / "check_html.py";
  if (!fs::exists(script)) WriteAll(script, kChecker);
  const RunResult r = RunProgram("/usr/bin/python3", {script, html_path});
  Page page;
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << r.out << r.err;
  if (j.is_discarded()) return page;
  page.errors = j["errors"].get<std::vector<std::string>>();
  page.urls = j["urls"].get<std::vector<std::string>>();
  page.tags = j["tags"].get<std::vector<std::string>>();
  page.text = j["text"].get<std::string>();
  return page;
}

bool Has(const std::vector<std::string>& list, const std::string& value) {
  for (const std::string& s : list) {
    if (s == value) return true;
  }
  return false;
}

// No script, no embedded frames or external objects, every URL in the page itself or a data: URI.
void ExpectSelfContained(const Page& page, const std::string& html) {
  for (const char* tag : {"script", "link", "iframe", "object", "embed", "base"}) EXPECT_FALSE(Has(page.tags, tag)) << tag;
  for (const std::string& url : page.urls) {
    EXPECT_TRUE(url.rfind("#", 0) == 0 || url.rfind("data:image/svg+xml;base64,", 0) == 0) << url.substr(0, 80);
  }
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("url("), std::string::npos);
  EXPECT_EQ(html.find("@import"), std::string::npos);
}

class ReportDemo : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scratch_ = new ScratchDir;
    fs::copy(MOCAPFORGE_SAMPLES_DIR, *scratch_ / "samples", fs::copy_options::recursive);
    formats::Config config;
    ASSERT_TRUE(formats::LoadConfigFile(*scratch_ / "samples/demo.toml", &config).ok());
    pipeline::RunOptions options;
    options.quiet = true;
    pipeline::PipelineResult result;
    const Status s = pipeline::RunPipeline(config, options, pipeline::Stage::kShards, {}, &result);
    ASSERT_TRUE(s.ok()) << s.message();
    out_ = config.output.dir;
    work_ = config.output.work;
  }
  static void TearDownTestSuite() { delete scratch_; }

  // The clip ids of the demo's report.json, in its order.
  static std::vector<std::string> ClipIds() {
    std::vector<std::string> ids;
    const json report = json::parse(ReadAll(out_ + "/report.json"), nullptr, false);
    if (report.is_discarded()) return ids;
    for (const json& c : report["clips"]) ids.push_back(c["id"].get<std::string>());
    return ids;
  }

  inline static ScratchDir* scratch_ = nullptr;
  inline static std::string out_, work_;
  ScratchDir tmp_;
};

constexpr const char* kDemoBlocks[] = {"fine_past",       "coarse_past",       "trajectory_positions",
                                       "trajectory_directions", "trajectory_heights", "trajectory_gaits",
                                       "root_velocity",   "contacts",          "future_positions",
                                       "future_directions", "pose"};

TEST_F(ReportDemo, WellFormedSelfContainedWithEveryBlockAndClip) {
  inspect::HtmlReportResult result;
  const std::string path = tmp_ / "report.html";
  const Status s = inspect::WriteHtmlReport(out_, path, inspect::HtmlReportOptions{}, &result);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(result.blocks, 11);
  EXPECT_EQ(result.clips, 2);
  EXPECT_EQ(result.renders, 0);
  EXPECT_EQ(result.report_json, out_ + "/report.json");
  EXPECT_TRUE(result.warnings.empty());
  const std::string html = ReadAll(path);
  EXPECT_EQ(html, result.html);
  const Page page = CheckPage(path);
  EXPECT_TRUE(page.errors.empty()) << page.errors.front();
  ExpectSelfContained(page, html);
  for (const char* block : kDemoBlocks) {
    EXPECT_NE(page.text.find(block), std::string::npos) << block;
    const std::string name = block;
    const bool is_x = name.find("past") != std::string::npos || name.rfind("trajectory", 0) == 0;
    EXPECT_NE(html.find("id=\"hist-" + std::string(is_x ? "x-" : "y-") + name + "\""), std::string::npos) << block;
  }
  ASSERT_EQ(ClipIds().size(), 2u);
  for (const std::string& clip : ClipIds()) {
    EXPECT_NE(page.text.find(clip), std::string::npos) << clip;
  }
  std::size_t svgs = 0;
  for (std::size_t p = html.find("<svg class=\"hist\""); p != std::string::npos; p = html.find("<svg class=\"hist\"", p + 1)) {
    ++svgs;
  }
  EXPECT_EQ(svgs, 11u);
  // The summary's figures, as the manifest has them.
  const json manifest = json::parse(ReadAll(out_ + "/manifest.json"));
  const long long train_rows = manifest["totals"]["train_rows"], val_rows = manifest["totals"]["val_rows"];
  auto grouped = [](long long v) {  // as the page writes them: narrow no-break spaces between thousands
    std::string digits = std::to_string(v), out;
    for (std::size_t i = 0; i < digits.size(); ++i) {
      if (i > 0 && (digits.size() - i) % 3 == 0) out += "\u202f";
      out += digits[i];
    }
    return out;
  };
  EXPECT_NE(page.text.find("2 in the dataset (2 train, 0 val), none skipped"), std::string::npos);
  EXPECT_NE(page.text.find(grouped(train_rows) + " train, " + grouped(val_rows) + " val"), std::string::npos);
  EXPECT_NE(page.text.find("X 1\u202f434 columns in 6 blocks, Y 310 columns in 5 blocks"), std::string::npos);
  // Per clip: duty factors and gait shares of report.json, and the terrain fit's residuals.
  const json report = json::parse(ReadAll(out_ + "/report.json"));
  for (const json& clip : report["clips"]) {
    char duty[16];
    std::snprintf(duty, sizeof duty, "%.2f", clip["labels"]["duty_factor"]["left_heel"].get<double>());
    EXPECT_NE(page.text.find(duty), std::string::npos) << duty;
    char stand[32];
    std::snprintf(stand, sizeof stand, "%.0f%%\u00a0stand", 100.0 * clip["labels"]["gait_share"]["stand"].get<double>());
    EXPECT_NE(page.text.find(stand), std::string::npos) << stand;
    if (clip.contains("terrain") && clip["terrain"].contains("contact_residual_max_m")) {
      char residual[64];
      std::snprintf(residual, sizeof residual, "contact residual max %.1f \u2192 %.1f mm",
                    1000.0 * clip["terrain"]["contact_residual_before_max_m"].get<double>(),
                    1000.0 * clip["terrain"]["contact_residual_max_m"].get<double>());
      EXPECT_NE(page.text.find(residual), std::string::npos) << residual;
    }
  }
}

TEST_F(ReportDemo, EmbedsRendersAsDataUrisClipFirst) {
  fs::create_directories(tmp_ / "renders");
  const std::string clip_svg =
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"40\" height=\"20\"><rect width=\"40\" height=\"20\" "
      "fill=\"#0a0\"/></svg>";
  const std::string mirror = ClipIds().at(1);  // "<id>~mirror"
  WriteAll(tmp_ / ("renders/" + mirror + ".svg"), clip_svg);
  WriteAll(tmp_ / "renders/aaa-other.svg", "<svg xmlns=\"http://www.w3.org/2000/svg\"/>");
  WriteAll(tmp_ / "renders/not-an-svg.txt", "x");
  inspect::HtmlReportOptions options;
  options.renders_dir = tmp_ / "renders";
  options.max_renders = 1;
  inspect::HtmlReportResult result;
  ASSERT_TRUE(inspect::WriteHtmlReport(out_, tmp_ / "r.html", options, &result).ok());
  EXPECT_EQ(result.renders, 1);
  ASSERT_EQ(result.warnings.size(), 1u);
  EXPECT_NE(result.warnings[0].find("1 of 2 SVGs in"), std::string::npos) << result.warnings[0];
  // base64 of the clip's SVG, computed by Python as an independent encoder.
  WriteAll(tmp_ / "b64.py", "import base64,sys;print(base64.b64encode(open(sys.argv[1],'rb').read()).decode())");
  const RunResult b64 = RunProgram("/usr/bin/python3", {tmp_ / "b64.py", tmp_ / ("renders/" + mirror + ".svg")});
  ASSERT_EQ(b64.exit_code, 0);
  const std::string encoded = b64.out.substr(0, b64.out.size() - 1);
  EXPECT_NE(result.html.find("src=\"data:image/svg+xml;base64," + encoded + "\""), std::string::npos);
  const Page page = CheckPage(tmp_ / "r.html");
  EXPECT_TRUE(page.errors.empty()) << page.errors.front();
  ExpectSelfContained(page, result.html);
  EXPECT_NE(page.text.find("clip " + mirror), std::string::npos);

  options.max_renders = 6;
  ASSERT_TRUE(inspect::MakeHtmlReport(out_, options, &result).ok());
  EXPECT_EQ(result.renders, 2);
  EXPECT_LT(result.html.find("clip " + mirror), result.html.find("aaa-other.svg"));
}

TEST_F(ReportDemo, EscapesTextFromReportJson) {
  const std::string dir = tmp_ / "dataset";
  fs::copy(out_, dir, fs::copy_options::recursive);
  json report = json::parse(ReadAll(dir + "/report.json"));
  const std::string evil_id = "evil<b>&\"clip\"'</td>";
  const std::string evil_reason = "<script>alert(\"x\")</script> & </table> more";
  report["clips"].push_back({{"id", evil_id}, {"source", "/data/<x>.bvh"}, {"status", "skipped"},
                             {"reason", evil_reason}});
  report["stages"]["ingest"]["note<marquee>"] = "<img src=x onerror=alert(1)>";
  WriteAll(dir + "/report.json", report.dump());
  inspect::HtmlReportResult result;
  ASSERT_TRUE(inspect::WriteHtmlReport(dir, tmp_ / "e.html", inspect::HtmlReportOptions{}, &result).ok());
  EXPECT_EQ(result.clips, 3);
  const Page page = CheckPage(tmp_ / "e.html");
  EXPECT_TRUE(page.errors.empty()) << page.errors.front();
  ExpectSelfContained(page, result.html);
  EXPECT_NE(page.text.find(evil_id), std::string::npos);
  EXPECT_NE(page.text.find(evil_reason), std::string::npos);
  EXPECT_NE(page.text.find("<img src=x onerror=alert(1)>"), std::string::npos);
  EXPECT_FALSE(Has(page.tags, "marquee"));
  EXPECT_NE(page.text.find("1 skipped"), std::string::npos);
  EXPECT_NE(result.html.find("<tr class=\"skipped\">"), std::string::npos);
}

TEST_F(ReportDemo, FindsTheWorkDirectoryReportWhenTheDatasetHasNone) {
  const std::string dir = tmp_ / "dataset";
  fs::copy(out_, dir, fs::copy_options::recursive);
  fs::remove(dir + "/report.json");
  inspect::HtmlReportResult result;
  ASSERT_TRUE(inspect::MakeHtmlReport(dir, inspect::HtmlReportOptions{}, &result).ok());
  EXPECT_EQ(result.report_json, work_ + "/report.json");
  EXPECT_EQ(result.clips, 2);
}

TEST_F(ReportDemo, CliExitCodes) {
  RunResult r = RunProgram(MOCAPFORGE_BINARY, {"report", out_, "-o", tmp_ / "cli.html"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "report: 11 block histograms, 2 clips, 0 renders -> " + (tmp_ / "cli.html") + "\n");
  EXPECT_TRUE(fs::exists(tmp_ / "cli.html"));
  // Usage: no -o, a bad --split.
  EXPECT_EQ(RunProgram(MOCAPFORGE_BINARY, {"report", out_}).exit_code, 2);
  r = RunProgram(MOCAPFORGE_BINARY, {"report", out_, "-o", tmp_ / "x.html", "--split", "test"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "mocapforge: error: --split: expected train, val or all, got 'test'\n");
  // Bad input: no dataset, --renders not a directory, an empty split.
  r = RunProgram(MOCAPFORGE_BINARY, {"report", tmp_ / "missing", "-o", tmp_ / "x.html"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err, "mocapforge: error: " + (tmp_ / "missing") +
                       ": no such directory (expected a dataset directory, output.dir of a build)\n");
  r = RunProgram(MOCAPFORGE_BINARY, {"report", out_, "-o", tmp_ / "x.html", "--renders", tmp_ / "nowhere"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("nowhere: --renders is not a directory"), std::string::npos) << r.err;
  r = RunProgram(MOCAPFORGE_BINARY, {"report", out_, "-o", tmp_ / "x.html", "--split", "val"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("the val split has no rows"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp_ / "x.html"));
  // An output that cannot be written names the file.
  r = RunProgram(MOCAPFORGE_BINARY, {"report", out_, "-o", tmp_ / "no/such/dir/x.html"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find(tmp_ / "no/such/dir/x.html"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace mocapforge
