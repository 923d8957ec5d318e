#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace tactex::testing {

/// A fresh, empty folder under the system's temporary directory, named after the running
/// test and the process (ctest runs tests in parallel processes), removed with everything
/// in it when it goes out of scope. `tag` tells apart several folders of one test.
class TempDir {
 public:
  explicit TempDir(const std::string& tag = "") {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "tactex_";
    if (info != nullptr) name += std::string(info->test_suite_name()) + "." + info->name() + "_";
    for (char& c : name) {
      if (c == '/') c = '_';  // parameterized tests' names hold slashes
    }
    if (!tag.empty()) name += tag + "_";
    path_ = std::filesystem::temp_directory_path() / (name + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace tactex::testing
