// Parsers of the annotation files beside a BVH: PFNN's .gait and .phase, and .labels.csv.
// One pass over the text held in memory, lines split in place, numbers read with
// std::from_chars straight into the output; no allocation per token.
#include "formats/annotations.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <string>
#include <system_error>

namespace mocapforge::formats {
namespace {

// ---- lines and tokens -------------------------------------------------------------------

// One line of the file without its line end; `number` is 1-based.
struct Line {
  std::string_view text;
  std::size_t number = 0;
};

// Splits text into lines at "\n", "\r\n" and lone "\r", after a UTF-8 byte order mark.
class LineScanner {
 public:
  explicit LineScanner(std::string_view text) : text_(text) {
    if (text_.size() >= 3 && std::memcmp(text_.data(), "\xEF\xBB\xBF", 3) == 0) {
      text_.remove_prefix(3);
    }
  }

  bool Next(Line* line) {
    if (pos_ >= text_.size()) return false;
    const std::size_t start = pos_;
    std::size_t stop = start;
    while (stop < text_.size() && text_[stop] != '\n' && text_[stop] != '\r') ++stop;
    pos_ = stop;
    ended_with_break_ = false;
    if (pos_ < text_.size()) {
      ended_with_break_ = true;
      if (text_[pos_] == '\r' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '\n') ++pos_;
      ++pos_;
    }
    ++number_;
    last_length_ = stop - start;
    line->text = text_.substr(start, stop - start);
    line->number = number_;
    return true;
  }

  // Line and column just after the last byte of the file (once Next has returned false).
  TextPosition End() const {
    if (number_ == 0) return {};
    if (ended_with_break_) return {number_ + 1, 1};
    return {number_, last_length_ + 1};
  }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t number_ = 0;
  std::size_t last_length_ = 0;
  bool ended_with_break_ = false;
};

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

std::size_t SkipBlanks(std::string_view s, std::size_t i) {
  while (i < s.size() && IsBlank(s[i])) ++i;
  return i;
}

std::size_t TokenEnd(std::string_view s, std::size_t i) {
  while (i < s.size() && !IsBlank(s[i])) ++i;
  return i;
}

std::string_view Trim(std::string_view s) {
  std::size_t b = 0;
  std::size_t e = s.size();
  while (b < e && IsBlank(s[b])) ++b;
  while (e > b && IsBlank(s[e - 1])) --e;
  return s.substr(b, e - b);
}

bool IsBlankLine(std::string_view s) { return SkipBlanks(s, 0) == s.size(); }

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto x = static_cast<unsigned char>(a[i]);
    const auto y = static_cast<unsigned char>(b[i]);
    if (std::tolower(x) != std::tolower(y)) return false;
  }
  return true;
}

// "'token'" for messages, shortened to 24 bytes, control bytes shown as '?'.
std::string Quote(std::string_view token) {
  if (token.empty()) return "an empty field";
  constexpr std::size_t kMax = 24;
  std::string out = "'";
  for (std::size_t i = 0; i < token.size() && i < kMax; ++i) {
    const auto u = static_cast<unsigned char>(token[i]);
    out += (u < 0x20 || u == 0x7f) ? '?' : token[i];
  }
  if (token.size() > kMax) out += "...";
  out += '\'';
  return out;
}

// Shortest round-trip spelling of a double, for messages.
std::string Number(double v) {
  char buffer[32];
  auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof(buffer), v);
  if (ec != std::errc()) return "?";
  return std::string(buffer, ptr);
}

enum class NumberResult { kOk, kNotANumber, kNotFinite };

// The whole token as one number: std::from_chars plus an optional leading '+'. NaN, Inf and
// values outside the range of a double are kNotFinite.
NumberResult ParseNumber(std::string_view token, double* value) {
  const char* p = token.data();
  const char* end = token.data() + token.size();
  if (p != end && *p == '+') {
    ++p;
    if (p != end && (*p == '+' || *p == '-')) return NumberResult::kNotANumber;
  }
  if (p == end) return NumberResult::kNotANumber;
  auto [ptr, ec] = std::from_chars(p, end, *value);
  if (ec == std::errc::result_out_of_range) {
    // from_chars stops at the end of the number it could not represent.
    return ptr == end ? NumberResult::kNotFinite : NumberResult::kNotANumber;
  }
  if (ec != std::errc() || ptr != end) return NumberResult::kNotANumber;
  if (!std::isfinite(*value)) return NumberResult::kNotFinite;
  return NumberResult::kOk;
}

Status BadAt(std::string_view source, std::size_t line, std::size_t column,
             const std::string& message) {
  return Status::At(ErrorKind::kBadInput, source, line, column, message);
}

// Column (1-based) of byte `offset` of a line.
std::size_t Col(std::size_t offset) { return offset + 1; }

// Reads one number token of a whitespace-separated row. `what` names the value in messages
// ("value 3 of 8"). Non-negative values only when `non_negative`.
Status ReadValue(std::string_view source, const Line& line, std::size_t begin, std::size_t end,
                 const std::string& what, const char* non_negative_what, double* value) {
  const std::string_view token = line.text.substr(begin, end - begin);
  switch (ParseNumber(token, value)) {
    case NumberResult::kNotANumber:
      return BadAt(source, line.number, Col(begin),
                   "expected a number as " + what + ", found " + Quote(token));
    case NumberResult::kNotFinite:
      return BadAt(source, line.number, Col(begin),
                   "expected a finite number as " + what + ", found " + Quote(token));
    case NumberResult::kOk:
      break;
  }
  if (non_negative_what != nullptr && *value < 0.0) {
    return BadAt(source, line.number, Col(begin),
                 std::string("expected ") + non_negative_what + " as " + what + ", found " +
                     Quote(token));
  }
  return Status::Ok();
}

// ---- labels -----------------------------------------------------------------------------

struct LabelName {
  std::string_view name;
  GaitClass gait;
};
constexpr LabelName kLabelNames[] = {
    {"stand", GaitClass::kStand}, {"walk", GaitClass::kWalk},   {"jog", GaitClass::kJog},
    {"jump", GaitClass::kJump},   {"crouch", GaitClass::kCrouch},
    {"run", GaitClass::kJog},     {"crawl", GaitClass::kCrouch},
};

bool LookUpLabel(std::string_view label, GaitClass* gait) {
  for (const LabelName& n : kLabelNames) {
    if (EqualsIgnoreCase(label, n.name)) {
      *gait = n.gait;
      return true;
    }
  }
  return false;
}

// A parsed interval with where it was written, for overlap messages.
struct PlacedInterval {
  GaitInterval interval;
  std::size_t line = 0;
  std::size_t column = 0;  // of the start field
};

// Field boundaries of one CSV row: [begin, end) byte ranges of the line, split at ','.
struct Field {
  std::size_t begin = 0;
  std::size_t end = 0;
};

}  // namespace

// ---- .gait ------------------------------------------------------------------------------

Status ParsePfnnGait(std::string_view text, std::string_view source,
                     std::vector<std::array<float, kPfnnGaitColumns>>* rows) {
  rows->clear();
  LineScanner scanner(text);
  Line line;
  while (scanner.Next(&line)) {
    if (IsBlankLine(line.text)) continue;
    std::array<float, kPfnnGaitColumns> row{};
    std::size_t i = SkipBlanks(line.text, 0);
    int count = 0;
    while (i < line.text.size()) {
      const std::size_t end = TokenEnd(line.text, i);
      if (count == kPfnnGaitColumns) {
        return BadAt(source, line.number, Col(i),
                     "expected the end of the row after 8 gait values, found " +
                         Quote(line.text.substr(i, end - i)));
      }
      double value = 0.0;
      const std::string what = "gait value " + std::to_string(count + 1) + " of 8";
      if (Status s = ReadValue(source, line, i, end, what, "a non-negative weight", &value);
          !s.ok()) {
        return s;
      }
      if (value > static_cast<double>(std::numeric_limits<float>::max())) {
        return BadAt(source, line.number, Col(i),
                     "expected a weight that fits a float as " + what + ", found " +
                         Quote(line.text.substr(i, end - i)));
      }
      row[static_cast<std::size_t>(count)] = static_cast<float>(value);
      ++count;
      i = SkipBlanks(line.text, end);
    }
    if (count < kPfnnGaitColumns) {
      // Point just after the last value (trailing blanks are not part of the row).
      std::size_t stop = line.text.size();
      while (stop > 0 && IsBlank(line.text[stop - 1])) --stop;
      return BadAt(source, line.number, Col(stop),
                   "expected 8 gait values per row (stand walk jog run crouch jump crawl "
                   "unused), found " +
                       std::to_string(count));
    }
    rows->push_back(row);
  }
  if (rows->empty()) {
    return BadAt(source, 1, 1,
                 "expected rows of 8 gait values (stand walk jog run crouch jump crawl unused), "
                 "found an empty file");
  }
  return Status::Ok();
}

// ---- .labels.csv ------------------------------------------------------------------------

Status ParseLabelsCsv(std::string_view text, std::string_view source,
                      std::vector<GaitInterval>* intervals) {
  intervals->clear();
  std::vector<PlacedInterval> placed;
  LineScanner scanner(text);
  Line line;
  bool first = true;
  bool header = false;
  while (scanner.Next(&line)) {
    if (IsBlankLine(line.text)) continue;
    std::array<Field, 3> fields{};
    int count = 0;
    std::size_t begin = 0;
    for (;;) {
      const std::size_t comma = line.text.find(',', begin);
      const std::size_t end = comma == std::string_view::npos ? line.text.size() : comma;
      if (count == 3) {
        // A fourth field: point at the comma that opened it.
        return BadAt(source, line.number, Col(begin - 1),
                     "expected the end of the row after the label (rows are start,end,label), "
                     "found ','");
      }
      // Trim blanks: the field is [b, e).
      std::size_t b = SkipBlanks(line.text, begin);
      std::size_t e = end;
      while (e > b && IsBlank(line.text[e - 1])) --e;
      fields[static_cast<std::size_t>(count)] = {b, e};
      ++count;
      if (comma == std::string_view::npos) break;
      begin = comma + 1;
    }
    auto field_text = [&](int k) {
      const Field& f = fields[static_cast<std::size_t>(k)];
      return line.text.substr(f.begin, f.end - f.begin);
    };
    if (first) {
      first = false;
      if (count == 3 && EqualsIgnoreCase(field_text(0), "start") &&
          EqualsIgnoreCase(field_text(1), "end") && EqualsIgnoreCase(field_text(2), "label")) {
        header = true;
        continue;
      }
    }
    if (count < 3) {
      std::size_t stop = line.text.size();
      while (stop > 0 && IsBlank(line.text[stop - 1])) --stop;
      const char* after = count == 1 ? "the start time" : "the end time";
      return BadAt(source, line.number, Col(stop),
                   std::string("expected ',' after ") + after +
                       " (rows are start,end,label), found the end of the line");
    }
    PlacedInterval p;
    p.line = line.number;
    p.column = Col(fields[0].begin);
    // Field k as a time in seconds; `what` is "start" or "end".
    auto seconds = [&](int k, const char* what, double* out) {
      const std::size_t column = Col(fields[static_cast<std::size_t>(k)].begin);
      switch (ParseNumber(field_text(k), out)) {
        case NumberResult::kNotANumber:
          return BadAt(source, line.number, column,
                       std::string("expected the ") + what + " time in seconds, found " +
                           Quote(field_text(k)));
        case NumberResult::kNotFinite:
          return BadAt(source, line.number, column,
                       std::string("expected a finite ") + what + " time in seconds, found " +
                           Quote(field_text(k)));
        case NumberResult::kOk:
          break;
      }
      return Status::Ok();
    };
    double start = 0.0;
    if (Status st = seconds(0, "start", &start); !st.ok()) return st;
    if (start < 0.0) {
      return BadAt(source, line.number, Col(fields[0].begin),
                   "expected a non-negative start time in seconds, found " +
                       Quote(field_text(0)));
    }
    double stop = 0.0;
    if (Status st = seconds(1, "end", &stop); !st.ok()) return st;
    if (!(stop > start)) {
      return BadAt(source, line.number, Col(fields[1].begin),
                   "expected an end time greater than the start time " + Number(start) +
                       " s, found " + Quote(field_text(1)));
    }
    std::string_view label = field_text(2);
    if (label.size() >= 2 && label.front() == '"' && label.back() == '"') {
      label = Trim(label.substr(1, label.size() - 2));
    }
    GaitClass gait = GaitClass::kStand;
    if (!LookUpLabel(label, &gait)) {
      return BadAt(source, line.number, Col(fields[2].begin),
                   "expected a gait label (stand, walk, jog, jump, crouch, or the aliases run, "
                   "crawl), found " +
                       Quote(field_text(2)));
    }
    p.interval = {start, stop, gait};
    placed.push_back(p);
  }
  if (placed.empty()) {
    if (header) {
      const TextPosition end = scanner.End();
      return BadAt(source, end.line, end.column,
                   "expected a row start,end,label after the header, found the end of the file");
    }
    return BadAt(source, 1, 1, "expected rows start,end,label, found an empty file");
  }
  // Overlaps: sorted by start (then end, then line, so the order is total), each interval must
  // begin at or after the end of the one before. The message sits on the later of the two lines.
  std::vector<PlacedInterval> sorted = placed;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const PlacedInterval& a, const PlacedInterval& b) {
                     if (a.interval.start_s != b.interval.start_s) {
                       return a.interval.start_s < b.interval.start_s;
                     }
                     return a.interval.end_s < b.interval.end_s;
                   });
  // Report the overlap whose later line comes first in the file, so the message does not
  // depend on anything but the text.
  const PlacedInterval* worst_a = nullptr;
  const PlacedInterval* worst_b = nullptr;
  double furthest_end = -1.0;
  const PlacedInterval* furthest = nullptr;
  for (const PlacedInterval& cur : sorted) {
    if (furthest != nullptr && cur.interval.start_s < furthest_end) {
      const PlacedInterval* later = cur.line > furthest->line ? &cur : furthest;
      const PlacedInterval* earlier = later == &cur ? furthest : &cur;
      if (worst_a == nullptr || later->line < worst_a->line) {
        worst_a = later;
        worst_b = earlier;
      }
    }
    if (furthest == nullptr || cur.interval.end_s > furthest_end) {
      furthest_end = cur.interval.end_s;
      furthest = &cur;
    }
  }
  if (worst_a != nullptr) {
    const GaitInterval& a = worst_a->interval;
    const GaitInterval& b = worst_b->interval;
    return BadAt(source, worst_a->line, worst_a->column,
                 "expected intervals that do not overlap, found [" + Number(a.start_s) + ", " +
                     Number(a.end_s) + ") overlapping [" + Number(b.start_s) + ", " +
                     Number(b.end_s) + ") of line " + std::to_string(worst_b->line));
  }
  intervals->reserve(sorted.size());
  for (const PlacedInterval& p : sorted) intervals->push_back(p.interval);
  return Status::Ok();
}

// ---- .phase -----------------------------------------------------------------------------

Status ParsePfnnPhase(std::string_view text, std::string_view source,
                      std::vector<double>* phase_cycles) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  // Slack for values written with few digits (1.0000001, 6.283186).
  constexpr double kCyclesMax = 1.0 + 1e-6;
  constexpr double kRadiansMax = kTwoPi + 1e-5;
  const char* const kRange = "expected a phase in cycles [0, 1] or in radians [0, 2*pi], found ";
  phase_cycles->clear();
  LineScanner scanner(text);
  Line line;
  double max_value = 0.0;
  while (scanner.Next(&line)) {
    if (IsBlankLine(line.text)) continue;
    const std::size_t begin = SkipBlanks(line.text, 0);
    const std::size_t end = TokenEnd(line.text, begin);
    const std::string_view token = line.text.substr(begin, end - begin);
    double value = 0.0;
    if (Status s = ReadValue(source, line, begin, end, "the phase", nullptr, &value); !s.ok()) {
      return s;
    }
    if (value < 0.0 || value > kRadiansMax) {
      return BadAt(source, line.number, Col(begin), kRange + Quote(token));
    }
    const std::size_t next = SkipBlanks(line.text, end);
    if (next < line.text.size()) {
      return BadAt(source, line.number, Col(next),
                   "expected the end of the row after the phase (one value per row), found " +
                       Quote(line.text.substr(next, TokenEnd(line.text, next) - next)));
    }
    max_value = std::max(max_value, value);
    phase_cycles->push_back(value);
  }
  if (phase_cycles->empty()) {
    return BadAt(source, 1, 1, "expected rows of one phase value, found an empty file");
  }
  const double unit = max_value <= kCyclesMax ? 1.0 : kTwoPi;
  for (double& v : *phase_cycles) {
    v /= unit;
    v -= std::floor(v);  // [0, 1): one full cycle is 0
    if (!(v < 1.0)) v = 0.0;
  }
  return Status::Ok();
}

// ---- paths ------------------------------------------------------------------------------

std::string AnnotationPath(const std::string& bvh_path, std::string_view extension) {
  const std::size_t slash = bvh_path.find_last_of("/\\");
  const std::size_t name_start = slash == std::string::npos ? 0 : slash + 1;
  const std::string_view name = std::string_view(bvh_path).substr(name_start);
  std::string out = bvh_path;
  if (name.size() >= 4 && EqualsIgnoreCase(name.substr(name.size() - 4), ".bvh")) {
    out.resize(out.size() - 4);
  }
  out.append(extension);
  return out;
}

Status CheckRowCount(std::string_view source, std::size_t rows, std::size_t bvh_frames) {
  if (rows == bvh_frames) return Status::Ok();
  std::string message(source);
  message += ": expected " + std::to_string(bvh_frames) + " rows, one per BVH frame, found " +
             std::to_string(rows);
  return Status::Error(ErrorKind::kBadInput, std::move(message));
}

}  // namespace mocapforge::formats
