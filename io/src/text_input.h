// Internal: buffered line input from a plain file, a gzip file or a std::istream, and the small
// CSV helpers shared by the imu.csv and table readers and writers. Not installed.
#pragma once

#include <zlib.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

namespace handkin::io::detail {

/// Reads lines without copying them (string_views into an internal buffer, valid until the next
/// call). A UTF-8 byte-order mark at the start and the '\r' of CRLF line ends are removed.
/// Memory is bounded by the longest line (at most kMaxLine bytes, else InputError).
class LineSource {
 public:
  static constexpr std::size_t kMaxLine = 16u << 20;

  /// Opens `file`; names ending in ".gz" are checked for the gzip magic bytes and decompressed
  /// while reading. Errors (missing file, not gzip) are InputError naming the file.
  explicit LineSource(const std::filesystem::path& file);
  /// Reads a stream line by line (keeps latency low for `handkin run -`).
  LineSource(std::istream& in, std::string name);
  ~LineSource();
  LineSource(const LineSource&) = delete;
  LineSource& operator=(const LineSource&) = delete;

  /// Next line without its end; `terminated` is false for a last line that has no '\n'.
  bool next(std::string_view& line, bool& terminated);
  /// 1-based number of the line last returned.
  std::int64_t line_number() const { return line_no_; }
  const std::string& name() const { return name_; }

 private:
  std::size_t fill();  // reads more bytes after end_; returns the number read
  std::size_t read_raw(char* dst, std::size_t n);

  std::string name_;
  std::FILE* file_ = nullptr;
  gzFile gz_ = nullptr;
  std::istream* in_ = nullptr;
  std::string stream_line_;
  std::vector<char> buf_;
  std::size_t pos_ = 0;
  std::size_t end_ = 0;
  bool eof_ = false;
  std::int64_t line_no_ = 0;
};

/// The rows of a CSV body (the lines after its header), shared by the imu.csv and table
/// readers. Blank lines are allowed only at the end of the file (ignored with one warning at
/// finish()); a blank line followed by a row is an InputError. A last line without a line end
/// that has fewer cells than expected is a truncated row: it is dropped with a warning naming it
/// and the input ends there. Any other row with the wrong number of cells is an InputError.
class CsvRows {
 public:
  explicit CsvRows(LineSource& src) : src_(&src) {}
  /// The next row split into cells[0..n) (n = the header's column count) and the line itself
  /// (valid until the next call); false at the end of the input.
  bool next(std::string_view* cells, std::size_t n, std::string_view& line);
  /// Warns once about blank lines at the end, if there were any.
  void finish();

 private:
  LineSource* src_;
  std::int64_t first_blank_ = 0;
  std::int64_t blank_count_ = 0;
  bool ended_ = false;
  bool finished_ = false;
};

/// Splits `line` at commas into out[0..max); returns the total number of cells (may exceed max;
/// then only the first max are stored).
inline std::size_t split_cells(std::string_view line, std::string_view* out, std::size_t max) {
  std::size_t n = 0;
  const char* p = line.data();
  const char* const e = p + line.size();
  while (true) {
    const char* c = static_cast<const char*>(std::memchr(p, ',', static_cast<std::size_t>(e - p)));
    const char* stop = c ? c : e;
    if (n < max) out[n] = std::string_view(p, static_cast<std::size_t>(stop - p));
    ++n;
    if (!c) break;
    p = c + 1;
  }
  return n;
}

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

/// Parses a whole cell as a finite double (surrounding blanks and one leading '+' allowed).
inline bool parse_double(std::string_view s, double& v) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return false;
  return std::isfinite(v);
}

inline bool parse_int64(std::string_view s, std::int64_t& v) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

/// Shortest representation that reads back to the same double.
inline char* format_double(char* p, char* end, double v) { return std::to_chars(p, end, v).ptr; }
inline char* format_int64(char* p, char* end, std::int64_t v) {
  return std::to_chars(p, end, v).ptr;
}

/// A cell as it may be quoted in a message: printable ASCII kept, other bytes as \xNN, cut at
/// 40 characters.
std::string printable(std::string_view s, std::size_t max = 40);

/// "a, b, c".
std::string join(const std::vector<std::string>& items, const std::string& sep = ", ");

bool ends_with_gz(const std::filesystem::path& p);

}  // namespace handkin::io::detail
