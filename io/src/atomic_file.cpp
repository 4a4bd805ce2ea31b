#include "handkin/io/atomic_file.h"

#include <unistd.h>
#include <zlib.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <streambuf>
#include <system_error>
#include <vector>

#include "handkin/io/errors.h"

namespace handkin::io {

namespace {

/// A streambuf that gzip-compresses into a file (zlib gzwrite). Level 1: on imu.csv text it is
/// ~5x faster than the default level 6 for files ~8% larger.
class GzipWriteBuf : public std::streambuf {
 public:
  explicit GzipWriteBuf(const std::string& path) : buf_(1u << 18) {
    gz_ = gzopen(path.c_str(), "wb1");
    if (gz_) gzbuffer(gz_, 1u << 18);
    setp(buf_.data(), buf_.data() + buf_.size());
  }
  ~GzipWriteBuf() override {
    if (gz_) gzclose(gz_);
  }
  bool is_open() const { return gz_ != nullptr; }
  bool ok() const { return ok_; }
  /// Flushes and closes; false on any failure.
  bool close() {
    if (!gz_) return ok_;
    ok_ = drain() && ok_;
    ok_ = gzclose(gz_) == Z_OK && ok_;
    gz_ = nullptr;
    return ok_;
  }

 protected:
  int_type overflow(int_type ch) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(ch, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(ch);
      pbump(1);
    }
    return traits_type::not_eof(ch);
  }
  int sync() override { return drain() ? 0 : -1; }

 private:
  bool drain() {
    const std::ptrdiff_t n = pptr() - pbase();
    if (n > 0 && gz_) {
      if (gzwrite(gz_, pbase(), static_cast<unsigned>(n)) != static_cast<int>(n)) ok_ = false;
    }
    setp(buf_.data(), buf_.data() + buf_.size());
    return ok_;
  }
  gzFile gz_ = nullptr;
  std::vector<char> buf_;
  bool ok_ = true;
};

std::atomic<unsigned> g_counter{0};

std::filesystem::path temp_name(const std::filesystem::path& target) {
  std::string name(".");
  name += target.filename().string();
  name += ".tmp-";
  name += std::to_string(static_cast<long>(::getpid()));
  name += '-';
  name += std::to_string(g_counter.fetch_add(1));
  return target.parent_path() / name;
}

}  // namespace

struct AtomicOutputFile::Impl {
  std::filesystem::path target;
  std::filesystem::path temp;
  std::unique_ptr<GzipWriteBuf> gzbuf;
  std::ofstream file;
  std::ostream gzstream{nullptr};
  std::ostream* out = nullptr;
  bool committed = false;
};

AtomicOutputFile::AtomicOutputFile(const std::filesystem::path& target, bool gzip)
    : impl_(std::make_unique<Impl>()) {
  impl_->target = target;
  const std::filesystem::path dir =
      target.parent_path().empty() ? std::filesystem::path(".") : target.parent_path();
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw_input_error(target.string(), 0,
                      "cannot write: the folder " + dir.string() + " does not exist");
  if (std::filesystem::is_directory(target, ec))
    throw_input_error(target.string(), 0, "cannot write: found a folder, expected a file name");
  impl_->temp = temp_name(target);
  if (gzip) {
    impl_->gzbuf = std::make_unique<GzipWriteBuf>(impl_->temp.string());
    if (!impl_->gzbuf->is_open())
      throw_input_error(target.string(), 0,
                        "cannot create the file (" + std::string(std::strerror(errno)) +
                            "): expected a path this user may write");
    impl_->gzstream.rdbuf(impl_->gzbuf.get());
    impl_->out = &impl_->gzstream;
  } else {
    impl_->file.open(impl_->temp, std::ios::binary | std::ios::trunc);
    if (!impl_->file)
      throw_input_error(target.string(), 0,
                        "cannot create the file (" + std::string(std::strerror(errno)) +
                            "): expected a path this user may write");
    impl_->out = &impl_->file;
  }
}

AtomicOutputFile::~AtomicOutputFile() {
  if (!impl_ || impl_->committed) return;
  if (impl_->gzbuf) impl_->gzbuf->close();
  if (impl_->file.is_open()) impl_->file.close();
  std::error_code ec;
  std::filesystem::remove(impl_->temp, ec);
}

std::ostream& AtomicOutputFile::stream() { return *impl_->out; }

void AtomicOutputFile::commit() {
  if (impl_->committed) return;
  bool ok = static_cast<bool>(impl_->out->flush());
  if (impl_->gzbuf) {
    ok = impl_->gzbuf->close() && ok;
  } else {
    impl_->file.close();
    ok = ok && !impl_->file.fail();
  }
  if (!ok) {
    std::error_code ec;
    std::filesystem::remove(impl_->temp, ec);
    impl_->committed = true;
    throw std::runtime_error("write error on " + impl_->target.string() + " (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(impl_->temp, impl_->target, ec);
  impl_->committed = true;
  if (ec) {
    std::error_code ec2;
    std::filesystem::remove(impl_->temp, ec2);
    throw std::runtime_error("cannot rename " + impl_->temp.string() + " to " +
                             impl_->target.string() + ": " + ec.message());
  }
}

void write_file_atomic(const std::filesystem::path& target, const std::string& content) {
  AtomicOutputFile f(target);
  f.stream().write(content.data(), static_cast<std::streamsize>(content.size()));
  f.commit();
}

void check_output_file(const std::filesystem::path& target, const std::string& option) {
  namespace fs = std::filesystem;
  if (target.empty()) throw_input_error(option, 0, "found an empty path, expected a file name");
  std::error_code ec;
  if (fs::is_directory(target, ec))
    throw_input_error(option, 0,
                      "found the folder " + target.string() + ", expected a file name to write");
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  if (!fs::is_directory(dir, ec))
    throw_input_error(option, 0,
                      target.string() + ": the folder " + dir.string() +
                          " does not exist, expected an existing folder to write into");
  if (::access(dir.c_str(), W_OK) != 0)
    throw_input_error(option, 0,
                      target.string() + ": the folder " + dir.string() +
                          " is not writable, expected a folder this user may write");
}

void check_output_folder(const std::filesystem::path& dir, const std::string& option) {
  namespace fs = std::filesystem;
  if (dir.empty()) throw_input_error(option, 0, "found an empty path, expected a folder name");
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw_input_error(option, 0, "found the file " + dir.string() + ", expected a folder");
  fs::path d = fs::absolute(dir, ec);
  while (!d.empty() && !fs::exists(d, ec) && d.has_parent_path() && d.parent_path() != d)
    d = d.parent_path();
  if (fs::exists(d, ec) && !fs::is_directory(d, ec))
    throw_input_error(option, 0,
                      dir.string() + ": " + d.string() + " is a file, expected folders on the way");
  if (fs::is_directory(d, ec) && ::access(d.c_str(), W_OK) != 0)
    throw_input_error(option, 0,
                      dir.string() + ": the folder " + d.string() +
                          " is not writable, expected a folder this user may write");
}

}  // namespace handkin::io
