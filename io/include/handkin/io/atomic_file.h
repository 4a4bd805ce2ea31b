// Output files written atomically: a temporary file in the same folder, renamed onto the target
// by commit(). An interrupted run never leaves a truncated file behind.
#pragma once

#include <filesystem>
#include <memory>
#include <ostream>
#include <string>

namespace handkin::io {

class AtomicOutputFile {
 public:
  /// gzip: compress (zlib) while writing. A target that is a folder, whose folder does not
  /// exist, or whose temporary file cannot be created (permissions, a name too long, a read-only
  /// file system) is an InputError.
  AtomicOutputFile(const std::filesystem::path& target, bool gzip = false);
  ~AtomicOutputFile();  ///< removes the temporary file unless committed
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  std::ostream& stream();
  void commit();  ///< flush, close, rename; throws std::runtime_error on I/O failure

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Write a whole string atomically.
void write_file_atomic(const std::filesystem::path& target, const std::string& content);

/// For commands that check their outputs before long work: throws InputError naming `option`
/// unless `target` can be written as a file (not empty, not an existing folder, in an existing
/// folder this process may write).
void check_output_file(const std::filesystem::path& target, const std::string& option);
/// The same for an output folder (made later if missing): not empty, not an existing file, and
/// its nearest existing ancestor a folder this process may write.
void check_output_folder(const std::filesystem::path& dir, const std::string& option);

}  // namespace handkin::io
