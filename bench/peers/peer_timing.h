// Timing harness shared by the peer-comparison programs of bench/peers/ (run.sh): wall-clock
// (steady_clock) and process CPU (CLOCK_PROCESS_CPUTIME_ID, every thread of the process) times
// of repeated calls, their medians, and the output line run.sh collects. On a shared machine a
// single-threaded call's wall time includes the time it was descheduled; its CPU time does
// not, so run.sh's ratios use CPU time and show wall time beside it. Header-only, standard
// library and POSIX only, so a peer program that links nothing of mocapforge (assimp_bvh.cc)
// can use it. Not thread-safe (a program's own state).
#pragma once

#include <algorithm>
#include <cstdlib>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <time.h>

namespace mocapforge::bench_peers {

// A point in time on both clocks, seconds since arbitrary epochs.
struct Clock {
  double wall_s = 0.0;
  double cpu_s = 0.0;
  Clock operator-(const Clock& o) const { return {wall_s - o.wall_s, cpu_s - o.cpu_s}; }
};

inline Clock Now() {
  timespec cpu{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu);
  return {std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
              .count(),
          static_cast<double>(cpu.tv_sec) + 1e-9 * static_cast<double>(cpu.tv_nsec)};
}

struct Timings {
  std::vector<double> wall_s, cpu_s;
  std::size_t size() const { return wall_s.size(); }
};

// Times of each call of `body`: at least min_reps calls and at least min_total_s seconds of
// wall time in total (whichever takes longer), after `warmup` untimed calls. `body` returns
// the Clock difference it wants counted, so a caller can leave set-up and clean-up out.
template <typename Body>
Timings TimeRepeated(Body&& body, int min_reps, double min_total_s, int warmup = 1) {
  for (int i = 0; i < warmup; ++i) body();
  Timings t;
  double total = 0.0;
  while (static_cast<int>(t.size()) < min_reps || total < min_total_s) {
    const Clock c = body();
    t.wall_s.push_back(c.wall_s);
    t.cpu_s.push_back(c.cpu_s);
    total += c.wall_s;
  }
  return t;
}

inline double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

inline bool ReadWholeFile(const std::string& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  *out = std::move(ss).str();
  return true;
}

// The command line of the parse programs: [--min-reps N] [--min-time S] FILE.bvh... False
// (after printing the usage line for `program`) when no file is given.
struct ParseArgs {
  int min_reps = 10;
  double min_time_s = 1.0;
  std::vector<std::string> files;
};
inline bool ParseCommandLine(int argc, char** argv, const char* program, ParseArgs* args) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--min-reps" && i + 1 < argc) {
      args->min_reps = std::atoi(argv[++i]);
    } else if (a == "--min-time" && i + 1 < argc) {
      args->min_time_s = std::atof(argv[++i]);
    } else {
      args->files.push_back(a);
    }
  }
  if (args->files.empty()) {
    std::fprintf(stderr, "usage: %s [--min-reps N] [--min-time S] FILE.bvh...\n", program);
    return false;
  }
  return true;
}

// The line run.sh parses, tab-separated:
//   parse <impl> <file> <bytes> <frames> <reps> <median wall s> <median cpu s>
inline void PrintParseLine(const char* impl, const std::string& file, std::size_t bytes,
                           std::size_t frames, const Timings& t) {
  std::printf("parse\t%s\t%s\t%zu\t%zu\t%zu\t%.9f\t%.9f\n", impl, file.c_str(), bytes,
              frames, t.size(), Median(t.wall_s), Median(t.cpu_s));
  std::fflush(stdout);
}

}  // namespace mocapforge::bench_peers
