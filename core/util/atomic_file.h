#pragma once
// Outputs appear whole or not at all (issue 4, "Export"): a crash, a full disk
// or an exception half-way through never leaves half a mesh behind, and a
// previous good result is only replaced once the new one is complete.
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace urbanvoro {

/// An output that cannot be written (permissions, full disk, a file where a
/// folder should be): the user's environment, not a bug. Names the path and
/// the OS reason.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes `content` to `path` through a temporary file in the same folder and
/// a rename, so readers see either the old file or the new one. Throws
/// OutputError naming the path and the OS reason on failure; no
/// temporary file is left behind.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

/// Streams a large file through a temporary sibling; `commit()` renames it
/// into place. Without commit (exception), the destructor removes the
/// temporary. Errors (disk full, permissions) throw OutputError naming
/// the path.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::filesystem::path path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void write(std::string_view bytes);
  AtomicFileWriter& operator<<(std::string_view bytes) {
    write(bytes);
    return *this;
  }
  void commit();

 private:
  void flush();
  std::filesystem::path path_;
  std::filesystem::path tmp_;
  int fd_ = -1;
  std::string buffer_;
};

/// A sibling folder (OUTDIR/../.OUTDIR.tmp-XXXX) in which a whole output is
/// written. `commit()` moves every top-level entry into OUTDIR (creating it),
/// replacing previous results of the same names and leaving other files in
/// OUTDIR alone; the destructor removes the staging folder when `commit()` was
/// not reached (exception, cancellation).
class StagingDirectory {
 public:
  explicit StagingDirectory(std::filesystem::path target);
  ~StagingDirectory();
  StagingDirectory(const StagingDirectory&) = delete;
  StagingDirectory& operator=(const StagingDirectory&) = delete;

  /// Where to write: paths are relative to the staged OUTDIR.
  const std::filesystem::path& path() const { return staging_; }
  const std::filesystem::path& target() const { return target_; }
  /// `path() / relative`, creating its parent folders.
  std::filesystem::path file(const std::filesystem::path& relative) const;
  /// Moves the staged entries into the target folder.
  void commit();
  bool committed() const { return committed_; }

 private:
  std::filesystem::path target_;
  std::filesystem::path staging_;
  bool committed_ = false;
};

}  // namespace urbanvoro
