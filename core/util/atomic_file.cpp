#include "core/util/atomic_file.h"

#include <fcntl.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>
#include <vector>

namespace urbanvoro {
namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const std::string& what, const fs::path& path, int err) {
  throw OutputError(what + " '" + path.string() + "': " + std::strerror(err));
}

fs::path normalized_target(const fs::path& p) {
  fs::path abs = fs::absolute(p).lexically_normal();
  if (abs.filename().empty()) abs = abs.parent_path();
  return abs;
}

// A fresh, unique folder next to `target` (same file system, so rename works).
fs::path make_sibling_temp_dir(const fs::path& target) {
  std::string templ =
      (target.parent_path() / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
  std::vector<char> buf(templ.begin(), templ.end());
  buf.push_back('\0');
  if (!mkdtemp(buf.data())) fail("cannot create a staging folder beside", target, errno);
  return fs::path(buf.data());
}

void remove_quietly(const fs::path& p) {
  std::error_code ec;
  fs::remove_all(p, ec);
}

// Moves `from` onto `to`: folders merge entry by entry, files (and folders
// in `whole`) replace what was there.
void move_into(const fs::path& from, const fs::path& to, const fs::path& rel,
               const std::vector<fs::path>& whole) {
  std::error_code ec;
  const bool from_dir = fs::is_directory(from);
  const auto to_status = fs::symlink_status(to, ec);
  const bool to_exists = fs::exists(to_status);
  bool replace_whole = !from_dir;
  for (const auto& w : whole)
    if (w == rel) replace_whole = true;

  if (from_dir && to_exists && fs::is_directory(to_status) && !replace_whole) {
    for (const auto& entry : fs::directory_iterator(from))
      move_into(entry.path(), to / entry.path().filename(), rel / entry.path().filename(), whole);
    return;
  }
  if (!from_dir && to_exists && !fs::is_directory(to_status)) {
    // rename(2) replaces a file atomically.
    if (::rename(from.c_str(), to.c_str()) != 0) fail("cannot replace", to, errno);
    return;
  }
  fs::path old;
  if (to_exists) {
    // Keep the old entry until the new one is in place.
    old = to;
    old += ".old-" + std::to_string(::getpid());
    remove_quietly(old);
    if (::rename(to.c_str(), old.c_str()) != 0) fail("cannot move aside", to, errno);
  }
  if (::rename(from.c_str(), to.c_str()) != 0) {
    const int err = errno;
    if (!old.empty()) (void)::rename(old.c_str(), to.c_str());
    fail("cannot move the new output into", to, err);
  }
  if (!old.empty()) remove_quietly(old);
}

}  // namespace

void write_file_atomic(const fs::path& path, std::string_view content) {
  AtomicFileWriter out(path);
  out.write(content);
  out.commit();
}

AtomicFileWriter::AtomicFileWriter(fs::path path) : path_(std::move(path)) {
  fs::path dir = path_.parent_path();
  if (dir.empty()) dir = ".";
  std::string templ = (dir / ("." + path_.filename().string() + ".tmp-XXXXXX")).string();
  std::vector<char> buf(templ.begin(), templ.end());
  buf.push_back('\0');
  fd_ = ::mkstemp(buf.data());
  if (fd_ < 0) fail("cannot write", path_, errno);
  tmp_ = fs::path(buf.data());
  buffer_.reserve(1 << 20);
}

AtomicFileWriter::~AtomicFileWriter() {
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink(tmp_.c_str());
  }
}

void AtomicFileWriter::write(std::string_view bytes) {
  if (fd_ < 0) throw std::logic_error("AtomicFileWriter: write after commit");
  buffer_.append(bytes.data(), bytes.size());
  if (buffer_.size() >= (1u << 20)) flush();
}

void AtomicFileWriter::flush() {
  const char* p = buffer_.data();
  std::size_t left = buffer_.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd_);
      fd_ = -1;
      ::unlink(tmp_.c_str());
      fail("cannot write", path_, err);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  buffer_.clear();
}

void AtomicFileWriter::commit() {
  if (fd_ < 0) return;
  flush();
  // mkstemp creates 0600; outputs are ordinary files.
  ::fchmod(fd_, 0644);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp_.c_str());
    fail("cannot write", path_, err);
  }
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp_.c_str());
    fail("cannot write", path_, err);
  }
}

StagingDirectory::StagingDirectory(fs::path target) : target_(normalized_target(target)) {
  std::error_code ec;
  if (fs::exists(target_, ec) && !fs::is_directory(target_, ec))
    throw OutputError("output '" + target_.string() +
                      "' exists and is not a folder; choose another -o");
  fs::create_directories(target_.parent_path(), ec);
  if (ec)
    throw OutputError("cannot create output folder '" + target_.parent_path().string() +
                      "': " + ec.message());
  staging_ = make_sibling_temp_dir(target_);
  ::chmod(staging_.c_str(), 0755);
}

StagingDirectory::~StagingDirectory() {
  if (!committed_) remove_quietly(staging_);
}

fs::path StagingDirectory::file(const fs::path& relative) const {
  const fs::path p = staging_ / relative;
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  if (ec)
    throw OutputError("cannot create folder '" + p.parent_path().string() + "': " + ec.message());
  return p;
}

void StagingDirectory::commit() {
  if (committed_) return;
  // constant/polyMesh is one unit: files left from an older mesh (sets,
  // zones) would not match the new points and faces.
  const std::vector<fs::path> whole{fs::path("constant") / "polyMesh"};
  std::error_code ec;
  if (!fs::exists(target_, ec)) {
    if (::rename(staging_.c_str(), target_.c_str()) != 0) fail("cannot create", target_, errno);
    committed_ = true;
    return;
  }
  for (const auto& entry : fs::directory_iterator(staging_))
    move_into(entry.path(), target_ / entry.path().filename(), entry.path().filename(), whole);
  remove_quietly(staging_);
  committed_ = true;
}

}  // namespace urbanvoro
