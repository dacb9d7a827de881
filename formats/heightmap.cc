// Heightmap readers and writer (formats/heightmap.h). Each parser makes one pass over the
// bytes with std::from_chars and no allocation per value; the sample count is bounded before
// anything is reserved (text grids grow with the text, which bounds them too). Line and column
// are tracked while scanning text; binary formats compute them on the error path only.
#include "formats/heightmap.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include "formats/file_io.h"
#include "formats/text_scan.h"

namespace mocapforge::formats {
namespace {

// Magnitudes below this round to a finite float: it is the midpoint between FLT_MAX and 2^128,
// which itself rounds (to even) to infinity. Comparing with FLT_MAX instead rejected
// "3.4028235e+38", the shortest text of FLT_MAX, which WriteTextGrid writes for a height of
// FLT_MAX read from a float32 file (found by fuzz/heightmap_fuzzer.cc).
constexpr double kFloatRoundLimit = 0x1.ffffffp+127;

// Converts a parsed value to a stored height; false when it is not finite or does not fit a
// float once scaled.
bool ToHeight(double value, double scale, double offset, float* out) {
  if (!std::isfinite(value)) return false;
  const double h = value * scale + offset;
  if (!std::isfinite(h) || std::fabs(h) >= kFloatRoundLimit) return false;
  *out = static_cast<float>(h);
  return true;
}

// Number of samples width * depth, or 0 when either is out of [2, max] or the product passes
// max_samples. Checked in 64 bits so hostile headers cannot overflow.
std::uint64_t CheckedSamples(std::uint64_t width, std::uint64_t depth, std::size_t max_samples) {
  if (width < 2 || depth < 2) return 0;
  if (width > max_samples || depth > max_samples) return 0;
  const std::uint64_t n = width * depth;
  if (n > max_samples) return 0;
  return n;
}

void StartHeightmap(const GridOptions& options, Heightmap* out) {
  out->width = 0;
  out->depth = 0;
  out->cell_m = options.cell_m;
  out->origin_x = options.origin_x;
  out->origin_z = options.origin_z;
  out->heights.clear();
}

// ---- text grid ---------------------------------------------------------------------------

class TextGridParser {
 public:
  TextGridParser(std::string_view text, std::string_view source, const GridOptions& options,
                 Heightmap* out)
      : begin_(text.data()),
        p_(text.data()),
        end_(text.data() + text.size()),
        source_(source),
        options_(options),
        out_(out) {}

  Status Run() {
    StartHeightmap(options_, out_);
    p_ = SkipUtf8Bom(p_, end_);
    line_start_ = p_;
    std::size_t width = 0;  // 0 until the first row is read
    std::size_t rows = 0;
    while (p_ != end_) {
      while (p_ != end_ && IsHorizontalSpace(*p_)) ++p_;
      if (p_ == end_) break;
      if (IsLineEnd(*p_) || *p_ == '#') {
        SkipLine();
        continue;
      }
      // A row of values.
      std::size_t count = 0;
      while (p_ != end_ && !IsLineEnd(*p_)) {
        if (IsHorizontalSpace(*p_)) {
          ++p_;
          continue;
        }
        const char* token = p_;
        while (p_ != end_ && !IsSpace(*p_)) ++p_;
        const std::string_view text(token, static_cast<std::size_t>(p_ - token));
        if (width != 0 && count == width) {
          return ErrorAt(token, "row " + std::to_string(rows + 1) + " has more than " +
                                    std::to_string(width) + " values, expected " +
                                    std::to_string(width) + " as in the first row");
        }
        if (out_->heights.size() >= options_.max_samples) {
          return ErrorAt(token, "more than " + std::to_string(options_.max_samples) +
                                    " samples (GridOptions::max_samples)");
        }
        double value = 0.0;
        const char* number = token;
        if (number != p_ && *number == '+') ++number;
        const auto [ptr, ec] = std::from_chars(number, p_, value);
        if (number == p_ || (number != token && (*number == '-' || *number == '+')) ||
            (ec != std::errc() && ec != std::errc::result_out_of_range) || ptr != p_) {
          return ErrorAt(token, "expected a height, found " + QuoteToken(text));
        }
        float height = 0.0f;
        if (ec == std::errc::result_out_of_range ||
            !ToHeight(value, options_.height_scale, options_.height_offset_m, &height)) {
          return ErrorAt(token, "expected a finite height, found " + QuoteToken(text));
        }
        out_->heights.push_back(height);
        ++count;
      }
      if (width == 0) {
        if (count < 2) {
          return ErrorAt(p_, "expected at least 2 heights per row, found " + std::to_string(count));
        }
        width = count;
        // The text bounds the rows: reserve for as many rows as the first row's length fits.
        const std::size_t row_bytes = static_cast<std::size_t>(p_ - line_start_) + 1;
        const std::size_t rows_guess = static_cast<std::size_t>(end_ - begin_) / row_bytes + 1;
        out_->heights.reserve(std::min(options_.max_samples, rows_guess * width));
      } else if (count != width) {
        return ErrorAt(p_, "row " + std::to_string(rows + 1) + " has " + std::to_string(count) +
                               " values, expected " + std::to_string(width) +
                               " as in the first row");
      }
      ++rows;
      if (p_ != end_) SkipLineEnd();
    }
    if (rows < 2) {
      return ErrorAt(p_, "expected at least 2 rows of heights, found " + std::to_string(rows));
    }
    out_->width = static_cast<int>(width);
    out_->depth = static_cast<int>(rows);
    return Status::Ok();
  }

 private:
  void SkipLineEnd() {
    if (*p_ == '\r' && p_ + 1 != end_ && p_[1] == '\n') ++p_;
    ++p_;
    ++line_;
    line_start_ = p_;
  }
  void SkipLine() {
    while (p_ != end_ && !IsLineEnd(*p_)) ++p_;
    if (p_ != end_) SkipLineEnd();
  }
  Status ErrorAt(const char* where, const std::string& message) const {
    return Status::At(ErrorKind::kBadInput, source_, line_,
                      static_cast<std::size_t>(where - line_start_) + 1, message);
  }

  const char* begin_;
  const char* p_;
  const char* end_;
  const char* line_start_ = nullptr;
  std::size_t line_ = 1;
  std::string_view source_;
  const GridOptions& options_;
  Heightmap* out_;
};

// ---- PGM ---------------------------------------------------------------------------------

class PgmParser {
 public:
  PgmParser(std::string_view bytes, std::string_view source, const GridOptions& options,
            Heightmap* out)
      : bytes_(bytes), source_(source), options_(options), out_(out) {}

  Status Run() {
    StartHeightmap(options_, out_);
    if (bytes_.size() < 2 || bytes_[0] != 'P' || (bytes_[1] != '5' && bytes_[1] != '2')) {
      return ErrorAt(0, "expected a PGM file starting with 'P5' (binary) or 'P2' (ascii)");
    }
    const bool binary = bytes_[1] == '5';
    pos_ = 2;
    if (pos_ < bytes_.size() && !IsSpace(bytes_[pos_]) && bytes_[pos_] != '#') {
      return ErrorAt(pos_, "expected white space after the magic number");
    }
    std::uint64_t width = 0, height = 0, maxval = 0;
    if (Status s = HeaderNumber("the width", &width); !s.ok()) return s;
    const std::size_t width_at = number_at_;
    if (Status s = HeaderNumber("the height", &height); !s.ok()) return s;
    const std::size_t height_at = number_at_;
    if (Status s = HeaderNumber("the maximum grey value", &maxval); !s.ok()) return s;
    if (width < 2) return ErrorAt(width_at, "expected a width of at least 2 samples");
    if (height < 2) return ErrorAt(height_at, "expected a height of at least 2 samples");
    const std::uint64_t samples = CheckedSamples(width, height, options_.max_samples);
    if (samples == 0) {
      return ErrorAt(width_at, std::to_string(width) + " x " + std::to_string(height) +
                                   " samples is more than the limit of " +
                                   std::to_string(options_.max_samples) +
                                   " (GridOptions::max_samples)");
    }
    if (maxval < 1 || maxval > 65535) {
      return ErrorAt(number_at_, "expected a maximum grey value in [1, 65535], found " +
                                     std::to_string(maxval));
    }
    const double scale = options_.height_scale / static_cast<double>(maxval);
    if (binary) {
      // Exactly one white space byte ends the header.
      if (pos_ >= bytes_.size() || !IsSpace(bytes_[pos_])) {
        return ErrorAt(pos_, "expected one white space byte after the maximum grey value");
      }
      ++pos_;
      const std::uint64_t bytes_per_sample = maxval < 256 ? 1 : 2;
      const std::uint64_t need = samples * bytes_per_sample;
      const std::uint64_t have = bytes_.size() - pos_;
      if (have < need) {
        return ErrorAt(pos_, "expected " + std::to_string(need) + " bytes of pixel data (" +
                                 std::to_string(width) + " x " + std::to_string(height) +
                                 " samples), found " + std::to_string(have));
      }
      if (have > need) {
        return ErrorAt(pos_ + need, "unexpected data after the " + std::to_string(need) +
                                        " bytes of pixel data");
      }
      out_->heights.resize(samples);
      const unsigned char* data = reinterpret_cast<const unsigned char*>(bytes_.data() + pos_);
      for (std::uint64_t i = 0; i < samples; ++i) {
        const std::uint64_t value =
            bytes_per_sample == 1 ? data[i] : (std::uint64_t{data[2 * i]} << 8) | data[2 * i + 1];
        if (value > maxval) {
          return ErrorAt(pos_ + i * bytes_per_sample,
                         SampleName(i, width) + " is " + std::to_string(value) +
                             ", more than the maximum grey value " + std::to_string(maxval));
        }
        if (!ToHeight(static_cast<double>(value), scale, options_.height_offset_m,
                      &out_->heights[i])) {
          return ErrorAt(pos_ + i * bytes_per_sample,
                         SampleName(i, width) + " does not give a finite height");
        }
      }
    } else {
      // An ascii sample takes at least one digit and one separator, so the bytes left bound
      // the samples the file can hold: reserve no more than that. (Sizing by the header alone
      // let the 17 bytes "P2 8192 8192 255\n" allocate and clear 256 MiB before finding no
      // data: found by fuzz/heightmap_fuzzer.cc, fuzz/findings/README.md.)
      const std::uint64_t room = (bytes_.size() - pos_) / 2 + 1;
      out_->heights.reserve(static_cast<std::size_t>(std::min(samples, room)));
      for (std::uint64_t i = 0; i < samples; ++i) {
        std::uint64_t value = 0;
        if (Status s = DataNumber(i, width, &value); !s.ok()) return s;
        if (value > maxval) {
          return ErrorAt(number_at_, SampleName(i, width) + " is " + std::to_string(value) +
                                         ", more than the maximum grey value " +
                                         std::to_string(maxval));
        }
        float height_m = 0.0f;
        if (!ToHeight(static_cast<double>(value), scale, options_.height_offset_m, &height_m)) {
          return ErrorAt(number_at_, SampleName(i, width) + " does not give a finite height");
        }
        out_->heights.push_back(height_m);
      }
      SkipSpaceAndComments();
      if (pos_ != bytes_.size()) {
        return ErrorAt(pos_, "unexpected data after " + std::to_string(samples) + " samples");
      }
    }
    out_->width = static_cast<int>(width);
    out_->depth = static_cast<int>(height);
    return Status::Ok();
  }

 private:
  static std::string SampleName(std::uint64_t i, std::uint64_t width) {
    return "sample (row " + std::to_string(i / width + 1) + ", column " +
           std::to_string(i % width + 1) + ")";
  }
  void SkipSpaceAndComments() {
    while (pos_ < bytes_.size()) {
      if (IsSpace(bytes_[pos_])) {
        ++pos_;
      } else if (bytes_[pos_] == '#') {
        while (pos_ < bytes_.size() && !IsLineEnd(bytes_[pos_])) ++pos_;
      } else {
        break;
      }
    }
  }
  // Parses an unsigned decimal at pos_ (after white space and comments) into *value.
  Status Number(const std::string& what, std::uint64_t* value) {
    SkipSpaceAndComments();
    number_at_ = pos_;
    const char* begin = bytes_.data() + pos_;
    const char* end = bytes_.data() + bytes_.size();
    const char* token_end = begin;
    while (token_end != end && !IsSpace(*token_end) && *token_end != '#') ++token_end;
    const std::string_view token(begin, static_cast<std::size_t>(token_end - begin));
    if (token.empty()) return ErrorAt(pos_, "expected " + what + ", found the end of the file");
    const auto [ptr, ec] = std::from_chars(begin, token_end, *value);
    if (ec == std::errc::result_out_of_range) {
      return ErrorAt(pos_, "expected " + what + ", found " + QuoteToken(token) + " (out of range)");
    }
    if (ec != std::errc() || ptr != token_end || token[0] == '+' || token[0] == '-') {
      return ErrorAt(pos_, "expected " + what + " (an unsigned integer), found " + QuoteToken(token));
    }
    pos_ += token.size();
    return Status::Ok();
  }
  Status HeaderNumber(const std::string& what, std::uint64_t* value) { return Number(what, value); }
  Status DataNumber(std::uint64_t i, std::uint64_t width, std::uint64_t* value) {
    return Number(SampleName(i, width), value);
  }
  Status ErrorAt(std::size_t offset, const std::string& message) const {
    const TextPosition at = PositionOf(bytes_, offset);
    return Status::At(ErrorKind::kBadInput, source_, at.line, at.column, message);
  }

  std::string_view bytes_;
  std::string_view source_;
  const GridOptions& options_;
  Heightmap* out_;
  std::size_t pos_ = 0;
  std::size_t number_at_ = 0;
};

float LoadFloat32Le(const char* p) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, p, 4);
  if constexpr (std::endian::native == std::endian::big) {
    bits =
        ((bits & 0xFFu) << 24) | ((bits & 0xFF00u) << 8) | ((bits >> 8) & 0xFF00u) | (bits >> 24);
  }
  return std::bit_cast<float>(bits);
}

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

double Heightmap::At(double x, double z) const {
  const double fx = std::clamp((x - origin_x) / cell_m, 0.0, static_cast<double>(width - 1));
  const double fz = std::clamp((z - origin_z) / cell_m, 0.0, static_cast<double>(depth - 1));
  const int ix = std::min(static_cast<int>(fx), width - 2);
  const int iz = std::min(static_cast<int>(fz), depth - 2);
  const double tx = fx - ix;
  const double tz = fz - iz;
  const float* row0 = heights.data() + static_cast<std::size_t>(iz) * width + ix;
  const float* row1 = row0 + width;
  const double h00 = row0[0], h10 = row0[1], h01 = row1[0], h11 = row1[1];
  const double h0 = h00 + tx * (h10 - h00);
  const double h1 = h01 + tx * (h11 - h01);
  return h0 + tz * (h1 - h0);
}

Status GridOptions::Check() const {
  std::string problems;
  auto add = [&](const std::string& p) {
    if (!problems.empty()) problems += '\n';
    problems += p;
  };
  if (!(cell_m > 0.0) || !std::isfinite(cell_m)) add("cell_m must be a finite number > 0");
  if (!std::isfinite(height_scale)) add("height_scale must be finite");
  if (!std::isfinite(height_offset_m)) add("height_offset_m must be finite");
  if (!std::isfinite(origin_x) || !std::isfinite(origin_z)) add("origin must be finite");
  const bool infer = raw_width == 0 && raw_depth == 0;
  if (!infer && (raw_width < 2 || raw_depth < 2)) {
    add("raw_width and raw_depth must both be 0 (infer a square grid) or both >= 2");
  }
  if (max_samples < 4) add("max_samples must be at least 4");
  if (problems.empty()) return Status::Ok();
  return Status::Error(ErrorKind::kConfig, "heightmap options: " + problems);
}

Status ParseTextGrid(std::string_view text, std::string_view source, const GridOptions& options,
                     Heightmap* out) {
  if (Status s = options.Check(); !s.ok()) return s;
  return TextGridParser(text, source, options, out).Run();
}

Status ParsePgm(std::string_view bytes, std::string_view source, const GridOptions& options,
                Heightmap* out) {
  if (Status s = options.Check(); !s.ok()) return s;
  return PgmParser(bytes, source, options, out).Run();
}

Status ParseRawFloat32(std::string_view bytes, std::string_view source, int width, int depth,
                       const GridOptions& options, Heightmap* out) {
  if (Status s = options.Check(); !s.ok()) return s;
  StartHeightmap(options, out);
  if (bytes.size() % 4 != 0) {
    return Status::At(ErrorKind::kBadInput, source, 1, 1,
                      "expected a multiple of 4 bytes of float32 heights, found " +
                          std::to_string(bytes.size()) + " bytes");
  }
  const std::uint64_t count = bytes.size() / 4;
  std::uint64_t w = 0, d = 0;
  if (width == 0 && depth == 0) {
    std::uint64_t side = static_cast<std::uint64_t>(std::sqrt(static_cast<double>(count)));
    while (side * side > count) --side;
    while ((side + 1) * (side + 1) <= count) ++side;
    if (side * side != count) {
      return Status::At(ErrorKind::kBadInput, source, 1, 1,
                        std::to_string(count) +
                            " float32 samples do not make a square grid: give the width and "
                            "depth (GridOptions::raw_width, raw_depth)");
    }
    w = d = side;
  } else {
    if (width < 2 || depth < 2) {
      return Status::Error(ErrorKind::kConfig,
                           std::string(source) + ": raw float32 width and depth must be >= 2");
    }
    w = static_cast<std::uint64_t>(width);
    d = static_cast<std::uint64_t>(depth);
  }
  const std::uint64_t samples = CheckedSamples(w, d, options.max_samples);
  if (samples == 0) {
    return Status::At(ErrorKind::kBadInput, source, 1, 1,
                      std::to_string(w) + " x " + std::to_string(d) + " samples is outside [2, " +
                          std::to_string(options.max_samples) +
                          "] (at least 2 x 2, at most GridOptions::max_samples)");
  }
  if (samples != count) {
    return Status::At(ErrorKind::kBadInput, source, 1, 1,
                      "expected " + std::to_string(samples * 4) + " bytes (" + std::to_string(w) +
                          " x " + std::to_string(d) + " float32 samples), found " +
                          std::to_string(bytes.size()));
  }
  out->heights.resize(samples);
  for (std::uint64_t i = 0; i < samples; ++i) {
    const float value = LoadFloat32Le(bytes.data() + 4 * i);
    if (!ToHeight(static_cast<double>(value), options.height_scale, options.height_offset_m,
                  &out->heights[i])) {
      return Status::At(ErrorKind::kBadInput, source, i / w + 1, i % w + 1,
                        "expected a finite height, found " +
                            std::string(std::isnan(value) ? "NaN" : "an infinite value") +
                            " (byte offset " + std::to_string(4 * i) + ")");
    }
  }
  out->width = static_cast<int>(w);
  out->depth = static_cast<int>(d);
  return Status::Ok();
}

std::string WriteTextGrid(const Heightmap& heightmap) {
  std::string out;
  out.reserve(heightmap.heights.size() * 10);
  char buffer[32];
  for (int iz = 0; iz < heightmap.depth; ++iz) {
    for (int ix = 0; ix < heightmap.width; ++ix) {
      if (ix != 0) out += ' ';
      const auto [ptr, ec] =
          std::to_chars(buffer, buffer + sizeof buffer, heightmap.Sample(ix, iz));
      out.append(buffer, static_cast<std::size_t>(ptr - buffer));
      (void)ec;  // 32 bytes always fit a float
    }
    out += '\n';
  }
  return out;
}

Status LoadHeightmapFile(const std::string& path, const GridOptions& options, Heightmap* out) {
  const std::size_t dot = path.find_last_of('.');
  const std::size_t slash = path.find_last_of('/');
  const std::string ext = dot == std::string::npos || (slash != std::string::npos && dot < slash)
                              ? std::string()
                              : Lower(std::string_view(path).substr(dot));
  if (ext != ".txt" && ext != ".pgm" && ext != ".f32" && ext != ".raw") {
    return Status::Error(ErrorKind::kBadInput,
                         path + ": unknown heightmap extension '" + ext +
                             "', expected .txt (text grid), .pgm, .f32 or .raw (float32)");
  }
  std::string bytes;
  if (Status s = ReadFileInto(path, &bytes); !s.ok()) return s;
  if (ext == ".txt") return ParseTextGrid(bytes, path, options, out);
  if (ext == ".pgm") return ParsePgm(bytes, path, options, out);
  return ParseRawFloat32(bytes, path, options.raw_width, options.raw_depth, options, out);
}

}  // namespace mocapforge::formats
