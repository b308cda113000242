#include "core/io/triangle_soup.h"

#include <algorithm>
#include <filesystem>

namespace urbanvoro {

std::string TriangleSoup::describe_source(std::size_t t) const {
  if (t >= triangle_source.size()) return "face " + std::to_string(t);
  const SourceLocation& s = triangle_source[t];
  std::string file = s.file < source_files.size() ? source_files[s.file] : std::string("<memory>");
  if (s.line > 0) return file + ":" + std::to_string(s.line);
  return file + "@byte " + std::to_string(s.byte_offset);
}

std::uint32_t TriangleSoup::patch_index(const std::string& name) {
  auto it = std::find(patch_names.begin(), patch_names.end(), name);
  if (it != patch_names.end()) return static_cast<std::uint32_t>(it - patch_names.begin());
  patch_names.push_back(name);
  return static_cast<std::uint32_t>(patch_names.size() - 1);
}

}  // namespace urbanvoro
