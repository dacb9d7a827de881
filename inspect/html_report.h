// `mocapforge report DIR -o report.html` (docs/cli.md): one self-contained HTML page about a built
// dataset: summary (clips, rows per split, shards, bytes, layout), the layout's blocks with their
// statistics, a histogram per block of its normalised values (inline SVG), the per-clip table of
// report.json (status and skip reasons, rows, contact duty factors, gait shares, terrain residuals)
// and a few render SVGs embedded as data: URIs. Inline CSS, no script, no external resource but
// a "play in 3D" link beside a render whose viewer page (inspect/view.h) sits next to it; every
// text from the files is HTML-escaped. Reads the shards in row blocks (inspect/dataset_stats.h):
// two passes, bounded memory. Not thread-safe (HDF5).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "formats/status.h"
#include "inspect/dataset_stats.h"

namespace mocapforge::inspect {

struct HtmlReportOptions {
  SplitSelection split = SplitSelection::kTrain;  // rows the statistics and histograms cover
  int bins = 40;                 // histogram bins per block, >= 1
  std::string renders_dir;       // *.svg files to embed ("" = none); a file named <clip id>.svg
                                 // is captioned with its clip
  int max_renders = 6;           // at most this many, in file name order
  std::string report_json;       // "" = DIR/report.json, else the work directory's (config attribute)
};

struct HtmlReportResult {
  std::string html;
  std::string report_json;       // the report.json used ("" when none was found)
  int blocks = 0;                // histograms drawn
  int clips = 0;                 // rows of the clip table
  int renders = 0;               // SVGs embedded
  std::vector<std::string> warnings;  // what was left out and why (no report.json, an unreadable render)
};

// Builds the page. Errors as inspect::OpenDataset and ComputeDatasetStats (kBadInput).
Status MakeHtmlReport(const std::string& dir, const HtmlReportOptions& options, HtmlReportResult* result);

// MakeHtmlReport, then writes the page to `path` atomically (kIo when it cannot).
Status WriteHtmlReport(const std::string& dir, const std::string& path, const HtmlReportOptions& options,
                       HtmlReportResult* result);

// &, <, >, " and ' as character references; other bytes unchanged (the page is UTF-8).
std::string HtmlEscape(std::string_view text);

}  // namespace mocapforge::inspect
