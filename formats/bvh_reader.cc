// BVH reader: parses from memory in one pass with no allocation per token. The HIERARCHY is
// small and parsed with a tokenizer that tracks line and column; the MOTION block is the bulk
// of every file and is parsed row by row with std::from_chars straight into the output array,
// counting lines only (columns are computed on the error path).
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <unordered_map>

#include "formats/bvh.h"
#include "formats/file_io.h"
#include "formats/text_scan.h"

namespace mocapforge::formats {
namespace {

constexpr std::string_view kChannelNames[6] = {"Xposition", "Yposition", "Zposition",
                                               "Xrotation", "Yrotation", "Zrotation"};

// ASCII case fold without a libc call per byte (keywords and channel names are ASCII).
inline char FoldCase(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c + ('a' - 'A')) : c; }

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (FoldCase(a[i]) != FoldCase(b[i])) return false;
  }
  return true;
}

// Parses one number at [p, end) as std::from_chars does, also accepting a leading '+'.
// Returns the end of the number, or nullptr if there is none. A number too large or too small
// for a double (1e400, 1e-400) returns its end with *value = NaN and *out_of_range = true, so
// callers reject it as a non-finite value and can say why.
const char* ParseDouble(const char* p, const char* end, double* value, bool* out_of_range) {
  const char* start = p;
  *out_of_range = false;
  if (p != end && *p == '+') ++p;
  if (p != start && p != end && (*p == '-' || *p == '+')) return nullptr;
  auto [ptr, ec] = std::from_chars(p, end, *value);
  if (ec == std::errc::result_out_of_range) {
    *value = std::numeric_limits<double>::quiet_NaN();
    *out_of_range = true;
    return ptr;
  }
  if (ec != std::errc()) return nullptr;
  return ptr;
}

const char* RangeNote(bool out_of_range) { return out_of_range ? " (out of range)" : ""; }

class Parser {
 public:
  Parser(std::string_view text, std::string_view source, BvhFile* out, const BvhLimits& limits)
      : p_(text.data()),
        end_(text.data() + text.size()),
        source_(source),
        out_(out),
        limits_(limits) {}

  Status Run() {
    out_->joints.clear();
    out_->motion.clear();
    out_->frame_count = 0;
    out_->frame_time_s = 0.0;
    out_->channel_count = 0;

    p_ = SkipUtf8Bom(p_, end_);  // UTF-8 BOM
    line_start_ = p_;
    SkipSpace();
    if (p_ == end_) return ErrorHere("empty file, expected 'HIERARCHY'");
    if (Status s = ExpectKeyword("HIERARCHY"); !s.ok()) return s;
    if (Status s = ParseHierarchy(); !s.ok()) return s;
    return ParseMotion();
  }

 private:
  // ---- locations and messages ---------------------------------------------------------
  Status ErrorAt(const char* where, std::string_view message) const {
    // Hierarchy tokens are always on the current line, so the running line counter is exact.
    return Status::At(ErrorKind::kBadInput, source_, line_,
                      static_cast<std::size_t>(where - line_start_) + 1, message);
  }
  Status ErrorHere(std::string_view message) const { return ErrorAt(p_, message); }

  // A short description of what stands at `where`: a quoted token, "end of file",
  // "end of line" or a byte value for binary data.
  std::string Describe(const char* where) const {
    if (where >= end_) return "end of file";
    if (IsLineEnd(*where)) return "end of line";
    const unsigned char c = static_cast<unsigned char>(*where);
    if (c < 0x20 || c == 0x7f) {
      char buf[40];
      std::snprintf(buf, sizeof buf, "binary data (byte 0x%02x)", c);
      return buf;
    }
    const char* stop = where;
    while (stop < end_ && !IsSpace(*stop) && stop - where < 24) ++stop;
    std::string token(where, stop);
    for (char& ch : token) {  // messages stay printable text (no NUL, no stray bytes)
      const unsigned char u = static_cast<unsigned char>(ch);
      if (u < 0x20 || u >= 0x7f) ch = '?';
    }
    if (stop < end_ && !IsSpace(*stop)) token += "...";
    return "'" + token + "'";
  }

  // ---- hierarchy tokenizer ------------------------------------------------------------
  void SkipSpace() {
    while (p_ < end_) {
      const char c = *p_;
      if (IsHorizontalSpace(c)) {
        ++p_;
      } else if (c == '\n' || c == '\r') {
        ++p_;
        if (c == '\r' && p_ < end_ && *p_ == '\n') ++p_;
        ++line_;
        line_start_ = p_;
      } else {
        break;
      }
    }
  }
  void SkipHorizontalSpace() {
    while (p_ < end_ && IsHorizontalSpace(*p_)) ++p_;
  }

  // The next token: '{' or '}' alone, or a run of characters up to white space or a brace.
  std::string_view PeekToken() const {
    if (p_ >= end_) return {};
    if (*p_ == '{' || *p_ == '}') return {p_, 1};
    const char* q = p_;
    while (q < end_ && !IsSpace(*q) && *q != '{' && *q != '}') ++q;
    return {p_, static_cast<std::size_t>(q - p_)};
  }
  std::string_view NextToken() {
    SkipSpace();
    std::string_view token = PeekToken();
    p_ += token.size();
    return token;
  }

  Status ExpectKeyword(std::string_view keyword) {
    SkipSpace();
    const char* at = p_;
    std::string_view token = PeekToken();
    if (!EqualsIgnoreCase(token, keyword)) {
      return ErrorAt(at, "expected '" + std::string(keyword) + "', found " + Describe(at));
    }
    p_ += token.size();
    return Status::Ok();
  }

  Status ExpectOpenBrace(std::string_view what) {
    SkipSpace();
    if (p_ >= end_ || *p_ != '{') {
      return ErrorHere("expected '{' to open " + std::string(what) + ", found " + Describe(p_));
    }
    ++p_;
    return Status::Ok();
  }

  Status ParseNumber(double* value, std::string_view what) {
    SkipSpace();
    const char* at = p_;
    bool out_of_range = false;
    const char* stop = ParseDouble(p_, end_, value, &out_of_range);
    if (stop == nullptr || (stop < end_ && !IsSpace(*stop) && *stop != '{' && *stop != '}')) {
      return ErrorAt(at, "expected a number as " + std::string(what) + ", found " + Describe(at));
    }
    if (!std::isfinite(*value)) {
      return ErrorAt(at, "expected a finite number as " + std::string(what) + ", found " +
                             Describe(at) + RangeNote(out_of_range));
    }
    p_ = stop;
    return Status::Ok();
  }

  Status ParseOffset(std::array<double, 3>* offset) {
    for (int axis = 0; axis < 3; ++axis) {
      static constexpr std::string_view kWhat[3] = {"the x value of OFFSET", "the y value of OFFSET",
                                                    "the z value of OFFSET"};
      if (Status s = ParseNumber(&(*offset)[axis], kWhat[axis]); !s.ok()) return s;
    }
    return Status::Ok();
  }

  // Joint names are the rest of the line (names may contain spaces), without a trailing '{'.
  Status ParseJointName(std::string_view keyword, std::string_view* name) {
    SkipHorizontalSpace();
    const char* start = p_;
    const char* stop = p_;
    while (stop < end_ && !IsLineEnd(*stop)) ++stop;
    const char* name_end = stop;
    while (name_end > start && IsHorizontalSpace(name_end[-1])) --name_end;
    bool brace = false;
    if (name_end > start && name_end[-1] == '{') {
      brace = true;
      --name_end;
      while (name_end > start && IsHorizontalSpace(name_end[-1])) --name_end;
    }
    if (name_end == start) {
      return ErrorAt(start, "expected a joint name after " + std::string(keyword) + ", found " +
                                Describe(start));
    }
    const std::size_t size = static_cast<std::size_t>(name_end - start);
    if (size > limits_.max_name_bytes) {
      return ErrorAt(start, "expected a joint name of at most " +
                                std::to_string(limits_.max_name_bytes) + " bytes, found " +
                                std::to_string(size));
    }
    for (const char* c = start; c < name_end; ++c) {
      const unsigned char u = static_cast<unsigned char>(*c);
      if (u < 0x20 && u != '\t') return ErrorAt(c, "expected a joint name, found " + Describe(c));
      if (*c == '{' || *c == '}') return ErrorAt(c, "expected a joint name, found '" + std::string(1, *c) + "'");
    }
    *name = std::string_view(start, size);
    // Leave the brace (if any) as the next token for ExpectOpenBrace.
    p_ = brace ? name_end : stop;
    if (brace) {
      while (*p_ != '{') ++p_;
    }
    return Status::Ok();
  }

  Status ParseChannels(BvhJoint* joint) {
    SkipSpace();
    const char* at = p_;
    std::string_view token = PeekToken();
    unsigned count = 0;
    auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), count);
    if (token.empty() || ec != std::errc() || ptr != token.data() + token.size() ||
        count > kMaxChannelsPerJoint) {
      return ErrorAt(at, "expected a channel count from 0 to 6, found " + Describe(at));
    }
    p_ += token.size();
    bool seen[6] = {};
    for (unsigned i = 0; i < count; ++i) {
      SkipSpace();
      const char* name_at = p_;
      std::string_view name = PeekToken();
      int index = -1;
      for (int c = 0; c < 6 && index < 0; ++c) {
        if (EqualsIgnoreCase(name, kChannelNames[c])) index = c;
      }
      if (index < 0) {
        return ErrorAt(name_at, "expected channel " + std::to_string(i + 1) + " of " +
                                    std::to_string(count) +
                                    " (Xposition, Yposition, Zposition, Xrotation, Yrotation or "
                                    "Zrotation), found " +
                                    Describe(name_at));
      }
      if (seen[index]) {
        return ErrorAt(name_at, "duplicate channel '" + std::string(kChannelNames[index]) +
                                    "' in joint '" + joint->name + "'");
      }
      seen[index] = true;
      joint->channels[i] = static_cast<BvhChannel>(index);
      p_ += name.size();
    }
    joint->channel_count = static_cast<std::uint8_t>(count);
    return Status::Ok();
  }

  struct Open {
    std::int32_t joint;      // index into out_->joints
    bool has_offset;
    bool has_channels;
    bool has_children;
  };

  Status ParseHierarchy() {
    std::vector<Open> stack;
    std::unordered_map<std::string_view, std::uint32_t> names;  // views into the text
    std::size_t channel_count = 0;

    for (;;) {
      SkipSpace();
      const char* at = p_;
      const std::string_view token = PeekToken();
      p_ += token.size();

      if (stack.empty()) {
        if (EqualsIgnoreCase(token, "MOTION") && !out_->joints.empty()) break;
        if (!EqualsIgnoreCase(token, "ROOT")) {
          return ErrorAt(at, std::string(out_->joints.empty() ? "expected 'ROOT'"
                                                               : "expected 'ROOT' or 'MOTION'") +
                                 ", found " + Describe(at));
        }
      }

      // ROOT opens a hierarchy at the top level only; inside a joint, children are JOINTs.
      if (stack.empty() || EqualsIgnoreCase(token, "JOINT")) {
        if (out_->joints.size() >= limits_.max_joints) {
          return ErrorAt(at, "expected at most " + std::to_string(limits_.max_joints) +
                                 " joints, found more");
        }
        const std::uint32_t joint_line = static_cast<std::uint32_t>(line_);
        std::string_view name;
        if (Status s = ParseJointName(token, &name); !s.ok()) return s;
        auto [it, inserted] = names.emplace(name, joint_line);
        if (!inserted) {
          return ErrorAt(name.data(), "duplicate joint name '" + std::string(name) +
                                          "' (first defined at line " +
                                          std::to_string(it->second) + ")");
        }
        if (Status s = ExpectOpenBrace("joint '" + std::string(name) + "'"); !s.ok()) return s;
        BvhJoint& joint = out_->joints.emplace_back();
        joint.name.assign(name);
        joint.parent = stack.empty() ? -1 : stack.back().joint;
        joint.line = joint_line;
        // A joint without a CHANNELS line has 0 channels, at the current end of the row.
        joint.first_channel = static_cast<std::uint32_t>(channel_count);
        if (!stack.empty()) stack.back().has_children = true;
        stack.push_back({static_cast<std::int32_t>(out_->joints.size() - 1), false, false, false});
        continue;
      }

      if (stack.empty()) continue;  // unreachable: handled above
      Open& open = stack.back();
      BvhJoint& joint = out_->joints[static_cast<std::size_t>(open.joint)];

      if (EqualsIgnoreCase(token, "OFFSET")) {
        if (open.has_offset) return ErrorAt(at, "duplicate OFFSET in joint '" + joint.name + "'");
        if (Status s = ParseOffset(&joint.offset); !s.ok()) return s;
        open.has_offset = true;
      } else if (EqualsIgnoreCase(token, "CHANNELS")) {
        if (open.has_channels) {
          return ErrorAt(at, "duplicate CHANNELS in joint '" + joint.name + "'");
        }
        if (open.has_children) {
          // MOTION columns follow the joints in file order; a late CHANNELS line would put
          // this joint's columns after its children's.
          return ErrorAt(at, "expected CHANNELS before the child joints of '" + joint.name + "'");
        }
        if (Status s = ParseChannels(&joint); !s.ok()) return s;
        joint.first_channel = static_cast<std::uint32_t>(channel_count);
        channel_count += joint.channel_count;
        open.has_channels = true;
      } else if (EqualsIgnoreCase(token, "End")) {
        if (Status s = ExpectKeyword("Site"); !s.ok()) return s;
        if (joint.has_end_site) {
          return ErrorAt(at, "duplicate End Site in joint '" + joint.name + "'");
        }
        if (Status s = ExpectOpenBrace("the End Site of '" + joint.name + "'"); !s.ok()) return s;
        if (Status s = ExpectKeyword("OFFSET"); !s.ok()) return s;
        if (Status s = ParseOffset(&joint.end_site); !s.ok()) return s;
        SkipSpace();
        if (p_ >= end_ || *p_ != '}') {
          return ErrorHere("expected '}' to close the End Site of '" + joint.name + "', found " +
                           Describe(p_));
        }
        ++p_;
        joint.has_end_site = true;
      } else if (token == "}") {
        if (!open.has_offset) {
          return ErrorAt(at, "expected OFFSET in joint '" + joint.name + "' before '}'");
        }
        stack.pop_back();
      } else if (token.empty()) {
        return ErrorAt(at, "unexpected end of file in the hierarchy: expected '}' to close joint '" +
                               joint.name + "' (line " + std::to_string(joint.line) + ")");
      } else {
        return ErrorAt(at, "expected OFFSET, CHANNELS, JOINT, End Site or '}' in joint '" +
                               joint.name + "', found " + Describe(at));
      }
    }
    out_->channel_count = channel_count;
    return Status::Ok();
  }

  // ---- motion --------------------------------------------------------------------------
  // Matches `word` (case-insensitive) at p_, then optional horizontal space and a ':'.
  Status ExpectLabel(std::string_view label) {
    SkipSpace();
    const char* at = p_;
    const char* q = p_;
    std::size_t i = 0;
    while (i < label.size()) {
      if (label[i] == ' ') {
        if (q >= end_ || !IsHorizontalSpace(*q)) break;
        while (q < end_ && IsHorizontalSpace(*q)) ++q;
        ++i;
        continue;
      }
      if (q >= end_ || FoldCase(*q) != FoldCase(label[i])) {
        break;
      }
      ++q;
      ++i;
    }
    if (i == label.size()) {
      while (q < end_ && IsHorizontalSpace(*q)) ++q;
      if (q < end_ && *q == ':') {
        p_ = q + 1;
        SkipHorizontalSpace();
        return Status::Ok();
      }
    }
    return ErrorAt(at, "expected '" + std::string(label) + ":', found " + Describe(at));
  }

  // After a header value: only white space until the end of the line.
  Status ExpectLineEnd(std::string_view after) {
    SkipHorizontalSpace();
    if (p_ < end_ && !IsLineEnd(*p_)) {
      return ErrorHere("expected the end of the line after " + std::string(after) + ", found " +
                       Describe(p_));
    }
    return Status::Ok();
  }

  Status ParseFrameCount(std::size_t* frames) {
    if (Status s = ExpectLabel("Frames"); !s.ok()) return s;
    const char* at = p_;
    const char* stop = p_;
    while (stop < end_ && std::isdigit(static_cast<unsigned char>(*stop))) ++stop;
    if (stop == at || (stop < end_ && !IsSpace(*stop))) {
      double v = 0;
      bool out_of_range = false;
      const char* num = ParseDouble(at, end_, &v, &out_of_range);
      if (num != nullptr && (num >= end_ || IsSpace(*num))) {
        if (v < 0) return ErrorAt(at, "expected a non-negative whole number of frames, found " + Describe(at));
        return ErrorAt(at, "expected a whole number of frames, found " + Describe(at));
      }
      return ErrorAt(at, "expected the number of frames, found " + Describe(at));
    }
    std::uint64_t count = 0;
    auto [ptr, ec] = std::from_chars(at, stop, count);
    if (ec == std::errc::result_out_of_range) {
      return ErrorAt(at, "expected a frame count that fits the file, found " + Describe(at) +
                             " (too large)");
    }
    (void)ptr;
    p_ = stop;
    if (Status s = ExpectLineEnd("the frame count"); !s.ok()) return s;
    if (count == 0) return ErrorAt(at, "expected at least 1 frame, found 0");
    *frames = static_cast<std::size_t>(count);
    frames_at_ = at;
    frames_line_ = line_;
    frames_line_start_ = line_start_;
    return Status::Ok();
  }

  Status ParseFrameTime() {
    if (Status s = ExpectLabel("Frame Time"); !s.ok()) return s;
    const char* at = p_;
    double t = 0;
    bool out_of_range = false;
    const char* stop = ParseDouble(p_, end_, &t, &out_of_range);
    if (stop == nullptr || (stop < end_ && !IsSpace(*stop))) {
      return ErrorAt(at, "expected the frame time in seconds, found " + Describe(at));
    }
    if (!std::isfinite(t) || t <= 0.0) {
      return ErrorAt(at, "expected a positive, finite frame time in seconds, found " +
                             Describe(at) + RangeNote(out_of_range));
    }
    if (t > 60.0) {
      return ErrorAt(at, "expected a frame time of at most 60 s, found " + Describe(at));
    }
    p_ = stop;
    if (Status s = ExpectLineEnd("the frame time"); !s.ok()) return s;
    out_->frame_time_s = t;
    return Status::Ok();
  }

  Status MotionError(const char* where, std::size_t line, const char* line_start,
                     std::string_view message) const {
    return Status::At(ErrorKind::kBadInput, source_, line,
                      static_cast<std::size_t>(where - line_start) + 1, message);
  }

  Status ParseMotion() {
    const char* motion_at = p_ - 6;
    const std::size_t motion_line = line_;
    const char* motion_line_start = line_start_;
    std::size_t frames = 0;
    if (Status s = ParseFrameCount(&frames); !s.ok()) return s;
    if (Status s = ParseFrameTime(); !s.ok()) return s;

    const std::size_t channels = out_->channel_count;
    if (channels == 0) {
      return MotionError(motion_at, motion_line, motion_line_start,
                         "expected at least one channel in the hierarchy, found none");
    }
    // Every value takes at least one character and one separator, so the rest of the file
    // bounds the frame count before anything is allocated (2^40 frames fails here at once).
    const std::size_t remaining = static_cast<std::size_t>(end_ - p_);
    if (frames > remaining / (2 * channels) + 1) {
      return MotionError(frames_at_, frames_line_, frames_line_start_,
                         "expected a frame count that fits the file: " + std::to_string(frames) +
                             " frames of " + std::to_string(channels) +
                             " values cannot fit in the " + std::to_string(remaining) +
                             " bytes that follow");
    }
    // Forward kinematics keeps a pose (about 112 bytes) per joint and frame, so joints without
    // channels could make a small file ask for gigabytes: bound joints x frames too.
    // A real capture has well under one pose per byte of MOTION text (CMU: 0.04), so the
    // bound is also relative to the input: at most max_poses_per_byte per byte that follows.
    const std::size_t joints = out_->joints.size();
    const std::size_t allowed =
        std::min(limits_.max_poses, std::max(limits_.min_pose_budget, limits_.max_poses_per_byte * remaining));
    if (frames > allowed / joints) {
      return MotionError(frames_at_, frames_line_, frames_line_start_,
                         "expected at most " + std::to_string(allowed) + " joint poses (joints x frames) for " +
                             std::to_string(remaining) + " bytes of motion, found " + std::to_string(joints) +
                             " x " + std::to_string(frames));
    }
    out_->frame_count = frames;
    out_->motion.resize(frames * channels);

    double* dst = out_->motion.data();
    const char* p = p_;
    const char* const end = end_;
    std::size_t line = line_;
    const char* line_start = line_start_;
    auto next_line = [&](const char* q) {  // q points at a line end
      if (*q == '\r' && q + 1 < end && q[1] == '\n') ++q;
      ++line;
      line_start = q + 1;
      return q + 1;
    };
    auto skip_blank_lines = [&] {
      for (;;) {
        while (p < end && IsHorizontalSpace(*p)) ++p;
        if (p >= end || !IsLineEnd(*p)) return;
        p = next_line(p);
      }
    };
    // The frame-time line's end.
    if (p < end) p = next_line(p);

    for (std::size_t f = 0; f < frames; ++f) {
      skip_blank_lines();  // between rows
      if (p >= end) {
        return MotionError(p, line, line_start,
                           "unexpected end of file: expected " + std::to_string(frames) +
                               " frames (Frames: at line " + std::to_string(frames_line_) +
                               "), found " + std::to_string(f));
      }
      for (std::size_t c = 0; c < channels; ++c) {
        while (p < end && IsHorizontalSpace(*p)) ++p;
        if (p >= end || IsLineEnd(*p)) {
          return MotionError(p, line, line_start,
                             "expected " + std::to_string(channels) + " values in frame " +
                                 std::to_string(f + 1) + ", found " + std::to_string(c));
        }
        bool out_of_range = false;
        const char* stop = ParseDouble(p, end, dst, &out_of_range);
        if (stop == nullptr || (stop < end && !IsSpace(*stop))) {
          return MotionError(p, line, line_start,
                             "expected a number (value " + std::to_string(c + 1) + " of frame " +
                                 std::to_string(f + 1) + "), found " + Describe(p));
        }
        if (!std::isfinite(*dst)) {
          return MotionError(p, line, line_start,
                             "expected a finite number (value " + std::to_string(c + 1) +
                                 " of frame " + std::to_string(f + 1) + "), found " + Describe(p) +
                                 RangeNote(out_of_range));
        }
        ++dst;
        p = stop;
      }
      while (p < end && IsHorizontalSpace(*p)) ++p;
      if (p < end) {
        if (!IsLineEnd(*p)) {
          return MotionError(p, line, line_start,
                             "expected " + std::to_string(channels) + " values in frame " +
                                 std::to_string(f + 1) + ", found more");
        }
        p = next_line(p);
      }
    }
    skip_blank_lines();  // only white space may follow the last frame
    if (p < end) {
      return MotionError(p, line, line_start,
                         "expected the end of the file after " + std::to_string(frames) +
                             " frames (Frames: at line " + std::to_string(frames_line_) +
                             "), found " + Describe(p));
    }
    return Status::Ok();
  }

  const char* p_;
  const char* end_;
  std::string_view source_;
  BvhFile* out_;
  const BvhLimits& limits_;
  std::size_t line_ = 1;
  const char* line_start_ = nullptr;
  const char* frames_at_ = nullptr;
  std::size_t frames_line_ = 0;
  const char* frames_line_start_ = nullptr;
};

}  // namespace

std::string_view ChannelName(BvhChannel channel) {
  return kChannelNames[static_cast<int>(channel)];
}

Status ParseBvh(std::string_view text, std::string_view source_name, BvhFile* out,
                const BvhLimits& limits) {
  Parser parser(text, source_name, out, limits);
  return parser.Run();
}

Status BvhReader::Read(const std::string& path, BvhFile* out, const BvhLimits& limits) {
  last_bytes_ = 0;
  if (Status s = ReadFileInto(path, &buffer_); !s.ok()) return s;
  last_bytes_ = buffer_.size();
  return ParseBvh(buffer_, path, out, limits);
}

}  // namespace mocapforge::formats
