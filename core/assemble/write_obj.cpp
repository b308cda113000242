// OBJ output of an assembled domain: one `g` per patch, user coordinates.
#include <unistd.h>

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "core/assemble/assemble.h"

namespace urbanvoro {
namespace {

void append_double(std::string& out, double v) {
  // Shortest decimals that read back to the same double: the written
  // coordinates are exactly the input's (City4CFD prints 6 decimals).
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

}  // namespace

void write_domain_obj(const TriangleSoup& surface, const std::string& path,
                      const std::string& header_comment) {
  std::string text;
  text.reserve(surface.points.size() * 40 + surface.triangles.size() * 24);
  if (!header_comment.empty()) text += "# " + header_comment + "\n";
  for (std::size_t i = 0; i < surface.points.size(); ++i) {
    const Vec3 p = surface.user_point(i);
    text += "v ";
    append_double(text, p.x);
    text += ' ';
    append_double(text, p.y);
    text += ' ';
    append_double(text, p.z);
    text += '\n';
  }
  std::vector<std::vector<std::uint32_t>> by_patch(surface.patch_names.size());
  for (std::uint32_t t = 0; t < surface.triangles.size(); ++t) {
    const auto p = t < surface.triangle_patch.size() ? surface.triangle_patch[t] : 0;
    if (p < by_patch.size()) by_patch[p].push_back(t);
  }
  for (std::size_t p = 0; p < by_patch.size(); ++p) {
    if (by_patch[p].empty()) continue;
    text += "g " + surface.patch_names[p] + "\n";
    for (auto t : by_patch[p]) {
      const Triangle& tr = surface.triangles[t];
      text += "f " + std::to_string(tr[0] + 1) + " " + std::to_string(tr[1] + 1) + " " +
              std::to_string(tr[2] + 1) + "\n";
    }
  }
  const std::filesystem::path target(path);
  const std::filesystem::path tmp =
      target.string() + ".tmp." + std::to_string(static_cast<long>(::getpid()));
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f)
      throw std::runtime_error("cannot write " + tmp.string() +
                               ": check the folder exists and is writable");
    f.write(text.data(), static_cast<std::streamsize>(text.size()));
    f.flush();
    if (!f) {
      f.close();
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error("writing " + tmp.string() + " failed (disk full?)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, target, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("cannot rename " + tmp.string() + " to " + path + ": " + ec.message());
  }
}

}  // namespace urbanvoro
