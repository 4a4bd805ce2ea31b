// A temporary folder per test for the test programs of every area: named after the test and the
// process (ctest runs the tests of one program in parallel), removed when it goes out of scope,
// so that repeated test runs leave nothing behind in the system temp dir.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace handkin::test {

class ScopedTempDir {
 public:
  /// `<temp>/<prefix>_<suite>_<test>[_<tag>]_<pid>`, created empty.
  explicit ScopedTempDir(const std::string& prefix, const std::string& tag = {}) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    // Appended piece by piece: `"_" + std::string` trips GCC 12's -Wrestrict false positive.
    std::string name = prefix;
    for (const std::string& part :
         {std::string(info ? info->test_suite_name() : "x"), std::string(info ? info->name() : "y"),
          tag, std::to_string(static_cast<long>(::getpid()))}) {
      if (part.empty()) continue;
      name += '_';
      name += part;
    }
    for (char& c : name)
      if (c == '/') c = '_';  // parameterised tests' names
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScopedTempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScopedTempDir(const ScopedTempDir&) = delete;
  ScopedTempDir& operator=(const ScopedTempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  operator const std::filesystem::path&() const { return path_; }  // NOLINT: used as a path
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace handkin::test
