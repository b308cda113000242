// read_surface(): files, lists of files and folders (City4CFD's
// output_separately writes one OBJ per patch) into one TriangleSoup.
#include "core/io/read.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/io/text_scan.h"
#include "core/util/errors.h"

namespace urbanvoro {

using namespace io_detail;

namespace {

enum class Format { obj, stl, off, unknown };

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool is_gz(const std::filesystem::path& p) {
  return lower(p.extension().string()) == ".gz";
}

Format format_of(const std::filesystem::path& p) {
  std::filesystem::path q = is_gz(p) ? p.stem() : p;
  const std::string ext = lower(q.extension().string());
  if (ext == ".obj") return Format::obj;
  if (ext == ".stl") return Format::stl;
  if (ext == ".off") return Format::off;
  return Format::unknown;
}

std::string read_plain(const std::filesystem::path& p) {
  std::FILE* f = std::fopen(p.string().c_str(), "rb");
  if (!f) throw InputError(p.string(), 0, std::string("cannot open: ") + std::strerror(errno));
  std::string data;
  std::error_code ec;
  const auto size = std::filesystem::file_size(p, ec);
  if (!ec) data.reserve(static_cast<std::size_t>(size));
  char buf[1 << 16];
  std::size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) data.append(buf, got);
  const bool bad = std::ferror(f);
  std::fclose(f);
  if (bad) throw InputError(p.string(), 0, "read error");
  return data;
}

std::string read_gz(const std::filesystem::path& p) {
  gzFile f = gzopen(p.string().c_str(), "rb");
  if (!f) throw InputError(p.string(), 0, std::string("cannot open: ") + std::strerror(errno));
  gzbuffer(f, 1 << 17);
  std::string data;
  std::error_code ec;
  const auto size = std::filesystem::file_size(p, ec);
  if (!ec) data.reserve(static_cast<std::size_t>(std::min<std::uintmax_t>(size * 6, 1u << 30)));
  char buf[1 << 16];
  int got;
  while ((got = gzread(f, buf, sizeof buf)) > 0) data.append(buf, static_cast<std::size_t>(got));
  int err = Z_OK;
  const char* msg = gzerror(f, &err);
  std::string why = got < 0 ? std::string(msg ? msg : "error") : std::string();
  gzclose(f);
  if (got < 0)
    throw InputError(p.string(), 0,
                     "cannot decompress (" + why + "; after " + std::to_string(data.size()) +
                         " bytes): a truncated or damaged .gz file");
  return data;
}

TriangleSoup read_one(const std::filesystem::path& p, Format fmt, const ReadOptions& options) {
  const std::string name = p.string();
  const std::string data = is_gz(p) ? read_gz(p) : read_plain(p);
  switch (fmt) {
    case Format::obj:
      return parse_obj(data, name);
    case Format::stl:
      return parse_stl(data, name, options.stl_axes);
    case Format::off:
      return parse_off(data, name);
    case Format::unknown:
      break;
  }
  throw InputError(name, 0, "unsupported file type");
}

/// Appends `part` to `all`: patches by name (equal names join), file indices
/// and vertex indices shifted.
void append(TriangleSoup& all, TriangleSoup&& part, bool rename_default) {
  const std::uint32_t vbase = static_cast<std::uint32_t>(all.points.size());
  const std::uint32_t fbase = static_cast<std::uint32_t>(all.source_files.size());
  std::vector<std::uint32_t> patch_map(part.patch_names.size());
  for (std::size_t i = 0; i < part.patch_names.size(); ++i) {
    std::string name = part.patch_names[i];
    // One file per patch (output_separately): a file without groups is
    // named after itself.
    if (rename_default && part.patch_names.size() == 1 && name == "default" &&
        !part.source_files.empty())
      name = file_stem(part.source_files[0]);
    patch_map[i] = all.patch_index(name);
  }
  all.points.insert(all.points.end(), part.points.begin(), part.points.end());
  for (const Triangle& t : part.triangles)
    all.triangles.push_back({t[0] + vbase, t[1] + vbase, t[2] + vbase});
  for (std::uint32_t p : part.triangle_patch) all.triangle_patch.push_back(patch_map[p]);
  for (SourceLocation s : part.triangle_source) {
    s.file += fbase;
    all.triangle_source.push_back(s);
  }
  all.source_files.insert(all.source_files.end(), part.source_files.begin(),
                          part.source_files.end());
}

}  // namespace

TriangleSoup read_surface(const std::vector<std::filesystem::path>& inputs,
                          const ReadOptions& options) {
  if (inputs.empty()) throw InputError("<input>", 0, "no input file given");
  if (!(options.merge_tolerance >= 0) || !std::isfinite(options.merge_tolerance))
    throw InputError("<input>", 0, "merge tolerance must be a finite number >= 0");
  std::vector<std::pair<std::filesystem::path, Format>> files;
  for (const std::filesystem::path& in : inputs) {
    std::error_code ec;
    const auto st = std::filesystem::status(in, ec);
    if (ec || !std::filesystem::exists(st))
      throw InputError(in.string(), 0, "no such file or folder");
    if (std::filesystem::is_directory(st)) {
      std::vector<std::filesystem::path> found;
      for (const auto& e : std::filesystem::directory_iterator(in, ec))
        if (e.is_regular_file() && format_of(e.path()) != Format::unknown)
          found.push_back(e.path());
      if (ec) throw InputError(in.string(), 0, "cannot list folder: " + ec.message());
      if (found.empty())
        throw InputError(in.string(), 0,
                         "folder contains no .obj, .stl or .off files (optionally .gz)");
      std::sort(found.begin(), found.end());
      for (auto& f : found) files.emplace_back(f, format_of(f));
    } else {
      const Format fmt = format_of(in);
      if (fmt == Format::unknown)
        throw InputError(in.string(), 0,
                         "unsupported file type " + quote(in.extension().string()) +
                             ": expected .obj, .stl or .off (optionally .gz), or a folder of them");
      files.emplace_back(in, fmt);
    }
  }

  TriangleSoup all;
  if (files.size() == 1) {
    all = read_one(files[0].first, files[0].second, options);
  } else {
    for (const auto& [path, fmt] : files) append(all, read_one(path, fmt, options), true);
    merge_vertices(all, 0.0);
  }
  if (options.merge_tolerance > 0) merge_vertices(all, options.merge_tolerance);
  if (options.local_origin) translate_to_local_origin(all);
  return all;
}

}  // namespace urbanvoro
