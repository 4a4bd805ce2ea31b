#include "text_input.h"

#include <cerrno>
#include <cstring>

#include "handkin/io/errors.h"

namespace handkin::io::detail {

namespace {
constexpr std::size_t kChunk = 1u << 20;  // bytes per read
}

bool ends_with_gz(const std::filesystem::path& p) {
  const std::string s = p.string();
  return s.size() >= 3 && s.compare(s.size() - 3, 3, ".gz") == 0;
}

LineSource::LineSource(const std::filesystem::path& file) : name_(file.string()) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw_input_error(name_, 0, "is a folder, expected a file");
  file_ = std::fopen(name_.c_str(), "rb");
  if (!file_) throw_input_error(name_, 0, std::string("cannot open: ") + std::strerror(errno));
  if (ends_with_gz(file)) {
    unsigned char magic[2] = {0, 0};
    const std::size_t got = std::fread(magic, 1, 2, file_);
    std::fclose(file_);
    file_ = nullptr;
    if (got < 2 || magic[0] != 0x1f || magic[1] != 0x8b) {
      char found[32];
      if (got == 2)
        std::snprintf(found, sizeof found, "bytes %02x %02x", magic[0], magic[1]);
      else
        std::snprintf(found, sizeof found, "%zu byte(s)", got);
      throw_input_error(name_, 0,
                        std::string("not a gzip file: found ") + found +
                            ", expected the gzip signature 1f 8b (a name ending in .gz means "
                            "gzip-compressed)");
    }
    gz_ = gzopen(name_.c_str(), "rb");
    if (!gz_) throw_input_error(name_, 0, "cannot open as gzip");
    gzbuffer(gz_, 1u << 18);
  }
  buf_.resize(kChunk);
}

LineSource::LineSource(std::istream& in, std::string name) : name_(std::move(name)), in_(&in) {}

LineSource::~LineSource() {
  if (file_) std::fclose(file_);
  if (gz_) gzclose(gz_);
}

std::size_t LineSource::read_raw(char* dst, std::size_t n) {
  if (gz_) {
    const int got = gzread(gz_, dst, static_cast<unsigned>(n));
    int err = Z_OK;
    const char* msg = gzerror(gz_, &err);
    if (got < 0 || (err != Z_OK && err != Z_STREAM_END)) {
      std::string why = msg && *msg ? msg : "unknown error";
      const std::string prefix = name_ + ": ";  // gzerror prepends the path
      if (why.compare(0, prefix.size(), prefix) == 0) why.erase(0, prefix.size());
      throw_input_error(name_, line_no_,
                        "corrupt or truncated gzip data (zlib: " + why + ")" +
                            (line_no_ > 0 ? " after line " + std::to_string(line_no_) : "") +
                            ", expected a complete gzip stream");
    }
    return static_cast<std::size_t>(got);
  }
  const std::size_t got = std::fread(dst, 1, n, file_);
  if (got < n && std::ferror(file_))
    throw_input_error(name_, line_no_ + 1, std::string("read error: ") + std::strerror(errno));
  return got;
}

std::size_t LineSource::fill() {
  if (eof_) return 0;
  if (pos_ > 0) {  // keep the partial line, move it to the front
    std::memmove(buf_.data(), buf_.data() + pos_, end_ - pos_);
    end_ -= pos_;
    pos_ = 0;
  }
  if (end_ == buf_.size()) {
    if (buf_.size() >= kMaxLine)
      throw_input_error(name_, line_no_ + 1,
                        "line longer than 16 MB, expected CSV rows (is this a text file?)");
    buf_.resize(buf_.size() * 2);
  }
  const std::size_t got = read_raw(buf_.data() + end_, buf_.size() - end_);
  if (got == 0) eof_ = true;
  end_ += got;
  return got;
}

bool LineSource::next(std::string_view& line, bool& terminated) {
  if (in_) {
    if (!std::getline(*in_, stream_line_)) {
      if (in_->bad()) throw_input_error(name_, line_no_ + 1, "read error on the input stream");
      return false;
    }
    terminated = !in_->eof();
    line = stream_line_;
  } else {
    std::size_t scan_from = pos_;
    const char* nl = nullptr;
    while (true) {
      nl = static_cast<const char*>(std::memchr(buf_.data() + scan_from, '\n', end_ - scan_from));
      if (nl) break;
      const std::size_t scanned = end_ - pos_;
      if (fill() == 0) break;
      scan_from = pos_ + scanned;
    }
    if (nl) {
      const std::size_t stop = static_cast<std::size_t>(nl - buf_.data());
      line = std::string_view(buf_.data() + pos_, stop - pos_);
      pos_ = stop + 1;
      terminated = true;
    } else {
      if (pos_ == end_) return false;
      line = std::string_view(buf_.data() + pos_, end_ - pos_);
      pos_ = end_;
      terminated = false;
    }
  }
  ++line_no_;
  if (line_no_ == 1 && line.size() >= 3 && line.compare(0, 3, "\xEF\xBB\xBF") == 0)
    line.remove_prefix(3);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return true;
}

std::string printable(std::string_view s, std::size_t max) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (out.size() >= max) {
      out += "...";
      break;
    }
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    }
  }
  return out;
}

std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i) out += sep;
    out += items[i];
  }
  return out;
}

bool CsvRows::next(std::string_view* cells, std::size_t n, std::string_view& line) {
  if (ended_) return false;
  bool terminated = false;
  while (true) {
    if (!src_->next(line, terminated)) {
      ended_ = true;
      return false;
    }
    if (!trim(line).empty()) break;
    if (blank_count_++ == 0) first_blank_ = src_->line_number();
  }
  if (blank_count_ > 0)
    throw_input_error(src_->name(), first_blank_,
                      "found an empty line, expected a row of " + std::to_string(n) + " cells");
  const std::size_t got = split_cells(line, cells, n);
  if (got == n) return true;
  if (!terminated && got < n) {
    warn(src_->name() + ":" + std::to_string(src_->line_number()) +
         ": dropped the last line: it has " + std::to_string(got) + " of " + std::to_string(n) +
         " cells and no line end (the file is truncated)");
    ended_ = true;
    return false;
  }
  throw_input_error(src_->name(), src_->line_number(),
                    "found " + std::to_string(got) + " cells, expected " + std::to_string(n) +
                        " (one per header column)");
}

void CsvRows::finish() {
  if (finished_) return;
  finished_ = true;
  if (blank_count_ > 0)
    warn(src_->name() + ":" + std::to_string(first_blank_) + ": ignoring " +
         std::to_string(blank_count_) + " empty line(s) at the end of the file");
}

}  // namespace handkin::io::detail
