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
#include "temp_dir.h"

namespace handkin::io::test {

/// A fresh folder under the system temp dir, removed at the end of the test.
class TempDir : public ::handkin::test::ScopedTempDir {
 public:
  TempDir() : ScopedTempDir("handkin_io") {}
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
