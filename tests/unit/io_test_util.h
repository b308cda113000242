#pragma once
// Shared helpers of the io_* tests.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "core/io/read.h"
#include "core/util/errors.h"

namespace urbanvoro::test {

inline std::filesystem::path data_dir() {
  return std::filesystem::path(URBANVORO_DATA_DIR);
}

/// Runs `f`, expects an InputError, and returns it (for asserting file:line).
inline InputError expect_input_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected InputError, got another exception: " << e.what();
    return InputError("", 0, "wrong exception");
  }
  ADD_FAILURE() << "expected InputError, nothing was thrown";
  return InputError("", 0, "nothing thrown");
}

/// A fresh temporary folder, removed at scope exit.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("urbanvoro_io_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path write(const std::string& name, const std::string& content) const {
    const auto p = path_ / name;
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }

 private:
  std::filesystem::path path_;
};

inline std::size_t count_patch(const TriangleSoup& s, const std::string& name) {
  std::size_t n = 0;
  for (std::uint32_t p : s.triangle_patch) n += s.patch_names[p] == name;
  return n;
}

/// Signed volume enclosed by the soup (user coordinates relative to origin).
inline double signed_volume(const TriangleSoup& s) {
  double v = 0;
  for (const Triangle& t : s.triangles)
    v += dot(s.points[t[0]], cross(s.points[t[1]], s.points[t[2]])) / 6.0;
  return v;
}

}  // namespace urbanvoro::test
