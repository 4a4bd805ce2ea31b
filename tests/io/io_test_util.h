// Helpers for the io tests: a temporary folder per test, and a warning capture.
#pragma once

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "handkin/io/errors.h"

namespace handkin::io::test {

/// A fresh folder under the system temp dir, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("handkin_io_") + (info ? info->test_suite_name() : "x") + "_" +
                       (info ? info->name() : "y");
    name += '_';  // the process id keeps concurrent runs apart
    name += std::to_string(static_cast<long>(::getpid()));
    for (char& c : name)
      if (c == '/') c = '_';
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

inline std::vector<std::string>& captured_warnings() {
  static std::vector<std::string> w;
  return w;
}

/// Captures io::warn messages while alive.
class WarningCapture {
 public:
  WarningCapture() {
    captured_warnings().clear();
    set_warning_sink([](const std::string& m) { captured_warnings().push_back(m); });
  }
  ~WarningCapture() { set_warning_sink(nullptr); }
  const std::vector<std::string>& warnings() const { return captured_warnings(); }
  std::string all() const {
    std::string s;
    for (const auto& w : captured_warnings()) s += w + "\n";
    return s;
  }
};

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// `text` with the first occurrence of `from` replaced by `to` (a failure if there is none).
inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// Runs `f`, expects an InputError, returns its message ("" and a failure otherwise).
template <typename F>
std::string input_error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected InputError, got another exception: " << e.what();
    return "";
  }
  ADD_FAILURE() << "expected InputError, nothing was thrown";
  return "";
}

}  // namespace handkin::io::test
