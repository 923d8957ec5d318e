// Replays every seed input (tests/fuzz/corpus/<target>/) and every input a fuzzer once
// crashed on (tests/fuzz/regressions/<target>/) through the fuzz targets' entry points, so
// that what the fuzzers found stays fixed in builds without clang or libFuzzer.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz/fuzz_targets.h"

namespace tactex::fuzz {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> FilesIn(const fs::path& folder) {
  std::vector<fs::path> files;
  std::error_code error;
  if (!fs::is_directory(folder, error)) return files;
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (entry.is_regular_file()) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<uint8_t> ReadBytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class FuzzRegressionTest : public testing::TestWithParam<std::string_view> {};

TEST_P(FuzzRegressionTest, EverySeedAndEveryOnceCrashingInputIsHandled) {
  const fs::path root = TACTEX_FUZZ_DIR;
  const std::string target(GetParam());
  const std::vector<fs::path> seeds = FilesIn(root / "corpus" / target);
  ASSERT_FALSE(seeds.empty()) << "no seed corpus in " << (root / "corpus" / target);
  std::vector<fs::path> inputs = seeds;
  const std::vector<fs::path> crashes = FilesIn(root / "regressions" / target);
  inputs.insert(inputs.end(), crashes.begin(), crashes.end());
  for (const fs::path& input : inputs) {
    const std::vector<uint8_t> bytes = ReadBytes(input);
    EXPECT_NO_THROW(RunTarget(target, bytes)) << input;
  }
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzRegressionTest, testing::ValuesIn(kTargets),
                         [](const testing::TestParamInfo<std::string_view>& info) {
                           return std::string(info.param);
                         });

}  // namespace
}  // namespace tactex::fuzz
