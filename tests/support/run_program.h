// Test support shared by the test binaries that run programs (the mocapforge binary, python):
// whole-file reads and writes, shell quoting, and running a program with stdout and stderr
// captured. Header-only; POSIX.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/temp_dir.h"

namespace mocapforge::testing {

// The bytes of a file ("" when it cannot be read).
inline std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void WriteAll(const std::string& path, const std::string& data) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << data;
}

// `s` as one word for /bin/sh: in single quotes, each ' written as '\''.
inline std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

struct RunResult {
  int exit_code = -1;  // -1: not run, or killed by a signal
  std::string out;
  std::string err;
};

// Runs `program args...` through the shell with stdin from /dev/null; stdout and stderr go to
// files of one temporary directory per test binary and are read back.
inline RunResult RunProgram(const std::string& program, const std::vector<std::string>& args) {
  static const TempDir io("run-program");
  static int counter = 0;
  const std::string out_path = io / ("out-" + std::to_string(counter));
  const std::string err_path = io / ("err-" + std::to_string(counter));
  ++counter;
  std::string command = Quote(program);
  for (const std::string& a : args) {
    command += ' ';
    command += Quote(a);
  }
  command += " >" + Quote(out_path) + " 2>" + Quote(err_path) + " </dev/null";
  const int status = std::system(command.c_str());
  RunResult r;
  if (status != -1 && WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  r.out = ReadAll(out_path);
  r.err = ReadAll(err_path);
  return r;
}

}  // namespace mocapforge::testing
