// DESIGN.md section 10, docs/scaling.md: three partitions (`build --partition I/3`) run as separate
// processes by GNU parallel, reduced by `merge-stats`, then written by a second parallel run.
// The merged statistics equal a single build's to 1e-9 relative, the split is the same (also
// with an unreadable capture, which takes no validation slot), and the partitions' shards
// together hold the single build's rows (by clip, frame and terrain variant), each in the same
// split and with the same values. The shards are read with the HDF5 C++ API directly. GNU
// parallel missing is a failure, not a skip: ./run.sh installs it.
#include <gtest/gtest.h>

#include <H5Cpp.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "inspect/verify.h"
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

// Runs a shell command; its exit code, and its stderr in *err.
int Shell(const std::string& command, const std::string& err_path, std::string* err) {
  const int status = std::system((command + " 2>" + Quote(err_path) + " </dev/null").c_str());
  *err = ReadAll(err_path);
  return status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

template <typename T>
std::vector<T> Values(const H5::H5File& f, const std::string& name, const H5::PredType& type) {
  H5::DataSet set = f.openDataSet(name);
  std::vector<T> v(static_cast<std::size_t>(set.getSpace().getSimpleExtentNpoints()));
  if (!v.empty()) set.read(v.data(), type);
  return v;
}

std::vector<std::string> StringList(const H5::H5File& f, const std::string& name) {
  H5::Attribute attr = f.openAttribute(name);
  const hssize_t n = attr.getSpace().getSimpleExtentNpoints();
  const H5::StrType type = attr.getStrType();  // variable-length UTF-8, as written
  std::vector<char*> ptrs(static_cast<std::size_t>(n), nullptr);
  if (n > 0) attr.read(type, ptrs.data());
  std::vector<std::string> values;
  for (char* p : ptrs) values.emplace_back(p ? p : "");
  if (n > 0) H5Dvlen_reclaim(type.getId(), attr.getSpace().getId(), H5P_DEFAULT, ptrs.data());
  return values;
}

std::string StringAttribute(const H5::H5File& f, const std::string& name) {
  H5::Attribute attr = f.openAttribute(name);
  std::string value;
  attr.read(attr.getStrType(), value);
  return value;
}

// One row of a dataset, found by (clip name, frame, terrain variant): its split and the sum and
// sum of squares of its raw (denormalised) X and Y values.
using RowKey = std::tuple<std::string, std::uint32_t, std::uint16_t>;
struct RowValue {
  std::string split;
  double sum = 0.0;
  double sum_squares = 0.0;
};

// The rows of every shard the manifest of `dir` lists, into *rows; false when a key repeats.
bool CollectRows(const std::string& dir, std::map<RowKey, RowValue>* rows) {
  const json m = json::parse(ReadAll(dir + "/manifest.json"));
  for (const json& s : m["shards"]) {
    H5::H5File f(dir + "/" + s["name"].get<std::string>(), H5F_ACC_RDONLY);
    const json clips = json::parse(StringAttribute(f, "clips"));
    const auto clip = Values<std::uint32_t>(f, "/clip", H5::PredType::NATIVE_UINT32);
    const auto frame = Values<std::uint32_t>(f, "/frame", H5::PredType::NATIVE_UINT32);
    const auto terrain = Values<std::uint16_t>(f, "/terrain", H5::PredType::NATIVE_UINT16);
    const std::size_t n = clip.size();
    for (const char* side : {"X", "Y"}) {
      const auto values = Values<float>(f, std::string("/") + side, H5::PredType::NATIVE_FLOAT);
      const auto mean = Values<float>(f, std::string("/norm/") + side + "_mean", H5::PredType::NATIVE_FLOAT);
      const auto scale = Values<float>(f, std::string("/norm/") + side + "_std", H5::PredType::NATIVE_FLOAT);
      const std::size_t dim = mean.size();
      for (std::size_t r = 0; r < n; ++r) {
        const RowKey key{clips[clip[r]]["name"].get<std::string>(), frame[r], terrain[r]};
        RowValue& v = (*rows)[key];
        if (side[0] == 'X') {
          if (!v.split.empty()) return false;
          v.split = s["split"].get<std::string>();
        }
        for (std::size_t c = 0; c < dim; ++c) {
          const double raw = static_cast<double>(values[r * dim + c]) * static_cast<double>(scale[c]) +
                             static_cast<double>(mean[c]);
          v.sum += raw;
          v.sum_squares += raw * raw;
        }
      }
    }
  }
  return true;
}

// a and b agree to `relative`, relative to the larger magnitude of a, b and `scale`.
bool Close(double a, double b, double relative, double scale) {
  return std::abs(a - b) <= relative * std::max({std::abs(a), std::abs(b), scale});
}

void PartitionsEqualASingleBuild() {
  ScratchDir root;
  std::string err;
  if (Shell("command -v parallel >/dev/null", root / "err-which", &err) != 0) {
    FAIL() << "GNU parallel is not installed (Debian package 'parallel'; ./run.sh installs it): this test runs "
              "the partitions with it";
  }
  // Six captures (copies of two CMU files under other names, mirrored: 12 clips) and one that
  // cannot be read.
  fs::create_directories(root / "captures");
  for (int k = 0; k < 3; ++k) {
    fs::copy_file(std::string(MOCAPFORGE_CORPUS_DIR) + "/cmu/01_01.bvh", root / ("captures/long" + std::to_string(k) + ".bvh"));
    fs::copy_file(std::string(MOCAPFORGE_SAMPLES_DIR) + "/cmu/01_01_excerpt.bvh",
                  root / ("captures/short" + std::to_string(k) + ".bvh"));
  }
  WriteAll(root / "captures/broken.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n");
  // Partitions and the single build share the work directory (each clip's files are its own).
  auto config = [&](const std::string& out) {
    return "[input]\nfiles = [\"captures/*.bvh\"]\nprofile = \"auto\"\nmirror = true\n[output]\ndir = \"" + out +
           "\"\nwork = \"work\"\nshard_rows = 1500\nval_fraction = 0.34\nseed = 3\n";
  };
  WriteAll(root / "single.toml", config("single"));
  WriteAll(root / "parts.toml", config("parts"));
  const std::string bin = Quote(MOCAPFORGE_BINARY);

  // The single build: exit 1, the broken capture skipped.
  ASSERT_EQ(Shell(bin + " build -q " + Quote(root / "single.toml"), root / "err-single", &err), 1) << err;

  // Map (features and partial statistics), reduce, map (shards): every job exits 0, or 1 for the
  // partition that skipped the broken capture.
  const std::string map = "parallel --will-cite -j 3 --halt now,fail=1 " +
                          Quote(std::string(MOCAPFORGE_BINARY) + " build -q " + root / "parts.toml" +
                                " --partition {}/3; test $? -le 1") +
                          " ::: 0 1 2";
  ASSERT_EQ(Shell(map, root / "err-map1", &err), 0) << map << "\n" << err;
  for (int i = 0; i < 3; ++i) {
    const std::string part = root / ("parts/part-" + std::to_string(i) + "-of-3");
    ASSERT_TRUE(fs::exists(part + "/stats.h5")) << part;
    EXPECT_FALSE(fs::exists(part + "/manifest.json")) << part << ": shards before merge-stats";
  }
  ASSERT_EQ(Shell(bin + " merge-stats " + Quote(root / "parts") + " " + Quote(root / "parts/part-2-of-3") + " " +
                      Quote(root / "parts/part-0-of-3") + " " + Quote(root / "parts/part-1-of-3"),
                  root / "err-merge", &err),
            0)
      << err;
  ASSERT_EQ(Shell(map, root / "err-map2", &err), 0) << map << "\n" << err;

  // Merged statistics = the single build's, to 1e-9 relative; the same split.
  H5::H5File single(root / "single/stats.h5", H5F_ACC_RDONLY);
  H5::H5File merged(root / "parts/stats.h5", H5F_ACC_RDONLY);
  EXPECT_EQ(StringAttribute(merged, "kind"), "merged");
  EXPECT_EQ(StringList(merged, "parts").size(), 3u);
  EXPECT_EQ(StringList(merged, "val_groups"), StringList(single, "val_groups"));
  EXPECT_EQ(StringList(single, "val_groups").size(), 2u);  // round(0.34 x 6 groups with rows)
  for (const char* side : {"/X", "/Y"}) {
    SCOPED_TRACE(side);
    const std::string g = side;
    EXPECT_EQ(Values<double>(merged, g + "/count", H5::PredType::NATIVE_DOUBLE),
              Values<double>(single, g + "/count", H5::PredType::NATIVE_DOUBLE));
    const double count = Values<double>(single, g + "/count", H5::PredType::NATIVE_DOUBLE).at(0);
    const auto mean_s = Values<double>(single, g + "/mean", H5::PredType::NATIVE_DOUBLE);
    const auto mean_m = Values<double>(merged, g + "/mean", H5::PredType::NATIVE_DOUBLE);
    const auto m2_s = Values<double>(single, g + "/m2", H5::PredType::NATIVE_DOUBLE);
    const auto m2_m = Values<double>(merged, g + "/m2", H5::PredType::NATIVE_DOUBLE);
    ASSERT_EQ(mean_s.size(), mean_m.size());
    ASSERT_EQ(m2_s.size(), m2_m.size());
    int bad = 0;
    double worst_mean = 0.0, worst_m2 = 0.0;
    for (std::size_t c = 0; c < mean_s.size(); ++c) {
      const double spread = std::sqrt(m2_s[c] / count);  // a mean is compared relative to its column's std too
      const double mean_scale = std::max({std::abs(mean_s[c]), std::abs(mean_m[c]), spread});
      if (mean_scale > 0) worst_mean = std::max(worst_mean, std::abs(mean_m[c] - mean_s[c]) / mean_scale);
      if (m2_s[c] > 0) worst_m2 = std::max(worst_m2, std::abs(m2_m[c] - m2_s[c]) / m2_s[c]);
      if (!Close(mean_m[c], mean_s[c], 1e-9, spread) || !Close(m2_m[c], m2_s[c], 1e-9, 0.0)) {
        if (++bad <= 5) {
          ADD_FAILURE() << "column " << c << ": mean " << mean_m[c] << " vs " << mean_s[c] << ", m2 " << m2_m[c]
                        << " vs " << m2_s[c];
        }
      }
    }
    EXPECT_EQ(bad, 0);
    std::printf("%s: largest relative difference merged vs single: mean %.2e, m2 %.2e\n", side, worst_mean, worst_m2);
    const auto std_s = Values<float>(single, g + "/std", H5::PredType::NATIVE_FLOAT);
    const auto std_m = Values<float>(merged, g + "/std", H5::PredType::NATIVE_FLOAT);
    ASSERT_EQ(std_s.size(), std_m.size());
    for (std::size_t c = 0; c < std_s.size(); ++c) {
      EXPECT_NEAR(std_m[c], std_s[c], 1e-6 * std::abs(static_cast<double>(std_s[c]))) << "column " << c;
    }
  }

  // The partitions' shards together hold the single build's rows, each once, in the same split,
  // with the same raw values; each partition verifies.
  std::map<RowKey, RowValue> rows_single, rows_parts;
  ASSERT_TRUE(CollectRows(root / "single", &rows_single)) << "a row appears twice in the single build";
  for (int i = 0; i < 3; ++i) {
    const std::string part = root / ("parts/part-" + std::to_string(i) + "-of-3");
    if (!fs::exists(part + "/manifest.json")) continue;  // a partition the hash gave no clip
    const inspect::VerifyResult v = inspect::VerifyDataset(part);
    std::string problems;
    for (const inspect::VerifyProblem& p : v.problems) problems += inspect::FormatProblem(p) + "\n";
    EXPECT_TRUE(v.ok()) << problems;
    ASSERT_TRUE(CollectRows(part, &rows_parts)) << "a row appears in two partitions";
  }
  ASSERT_EQ(rows_parts.size(), rows_single.size());
  std::size_t val_rows = 0, mismatched = 0;
  for (const auto& [key, value] : rows_single) {
    const auto it = rows_parts.find(key);
    ASSERT_NE(it, rows_parts.end()) << std::get<0>(key) << " frame " << std::get<1>(key) << " is in no partition";
    EXPECT_EQ(it->second.split, value.split) << std::get<0>(key);
    if (!Close(it->second.sum, value.sum, 1e-4, std::sqrt(value.sum_squares)) ||
        !Close(it->second.sum_squares, value.sum_squares, 1e-4, 0.0)) {
      ++mismatched;
    }
    val_rows += value.split == "val" ? 1 : 0;
  }
  EXPECT_EQ(mismatched, 0u) << "rows whose values differ between the single and the partitioned build";
  EXPECT_GT(val_rows, 0u);
  EXPECT_LT(val_rows, rows_single.size());
  std::printf("%zu rows (%zu val) in the single build and in the 3 partitions\n", rows_single.size(), val_rows);
}

TEST(PartitionsWithGnuParallel, MergedStatisticsAndShardsEqualASingleBuild) {
  H5::Exception::dontPrint();
  try {
    PartitionsEqualASingleBuild();
  } catch (const H5::Exception& e) {
    FAIL() << "HDF5: " << e.getFuncName() << ": " << e.getDetailMsg();
  } catch (const std::exception& e) {
    FAIL() << e.what();
  }
}

}  // namespace
}  // namespace mocapforge
