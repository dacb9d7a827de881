// Status: the error value returned by every fallible function in mocapforge.
// Data errors are values carrying a location ("file:line:col: expected ..."); programming
// errors are assertions. No exception crosses an OpenMP region or main(). Thread-safe (value type).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace mocapforge {

// What went wrong, in the terms the command line reports (DESIGN.md section 9).
enum class ErrorKind : unsigned char {
  kNone = 0,
  kBadInput,  // a file the user gave cannot be read or is malformed (exit code 3)
  kConfig,    // a bad config file or option (exit code 2)
  kIo,        // the system refused a read or write (exit code 3 for inputs, 4 for outputs)
  kInternal,  // a bug (exit code 4)
};

// [[nodiscard]]: every function that returns a Status must have it looked at; dropping one is a
// compile warning (an error with MOCAPFORGE_WERROR), and an intended drop says so with (void).
class [[nodiscard]] Status {
 public:
  Status() = default;  // ok
  static Status Ok() { return Status(); }
  static Status Error(ErrorKind kind, std::string message) {
    return Status(kind, std::move(message));
  }
  // "source:line:column: message". line and column are 1-based.
  static Status At(ErrorKind kind, std::string_view source, std::size_t line, std::size_t column,
                   std::string_view message);

  bool ok() const { return kind_ == ErrorKind::kNone; }
  ErrorKind kind() const { return kind_; }
  const std::string& message() const { return message_; }

  // Exit code of DESIGN.md section 9 for a command that failed with this status.
  int ExitCode() const;

 private:
  Status(ErrorKind kind, std::string message) : kind_(kind), message_(std::move(message)) {}
  ErrorKind kind_ = ErrorKind::kNone;
  std::string message_;
};

// 1-based line and column of byte `offset` in `text`. A line ends at "\n", "\r\n" or a lone
// "\r"; the column counts bytes. Linear in offset: meant for error paths, not hot loops.
struct TextPosition {
  std::size_t line = 1;
  std::size_t column = 1;
};
TextPosition PositionOf(std::string_view text, std::size_t offset);

}  // namespace mocapforge
