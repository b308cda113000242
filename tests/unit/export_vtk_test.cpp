// VTK polyhedron output: the cells a reader rebuilds from `faces` /
// `faceoffsets` are the mesh's cells (closed, outward, same volumes), and the
// base64 encoding carries exactly the ASCII arrays.
#include <gtest/gtest.h>

#include <charconv>
#include <cstring>
#include <fstream>
#include <map>

#include "core/export/polymesh_writer.h"
#include "core/export/vtk_writer.h"
#include "export_test_meshes.h"

namespace fs = std::filesystem;
using namespace urbanvoro;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string array_text(const std::string& xml, const std::string& name, std::string* format) {
  const auto at = xml.find("Name=\"" + name + "\"");
  if (at == std::string::npos) return {};
  const auto f = xml.find("format=\"", at);
  *format = xml.substr(f + 8, xml.find('"', f + 8) - f - 8);
  const auto b = xml.find('>', at) + 1;
  return xml.substr(b, xml.find("</DataArray>", b) - b);
}

std::vector<double> ascii_values(const std::string& text) {
  std::vector<double> v;
  const char* p = text.data();
  const char* e = p + text.size();
  while (p < e) {
    while (p < e && std::isspace(static_cast<unsigned char>(*p))) ++p;
    if (p == e) break;
    double x;
    auto r = std::from_chars(p, e, x);
    if (r.ec != std::errc()) break;
    v.push_back(x);
    p = r.ptr;
  }
  return v;
}

std::string base64_decode(const std::string& text) {
  std::string out;
  unsigned buf = 0;
  int bits = 0;
  for (char c : text) {
    int v;
    if (c >= 'A' && c <= 'Z')
      v = c - 'A';
    else if (c >= 'a' && c <= 'z')
      v = c - 'a' + 26;
    else if (c >= '0' && c <= '9')
      v = c - '0' + 52;
    else if (c == '+')
      v = 62;
    else if (c == '/')
      v = 63;
    else
      continue;
    buf = (buf << 6) | v;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((buf >> bits) & 0xff);
    }
  }
  return out;
}

template <class T>
std::vector<double> binary_values(const std::string& text) {
  const std::string raw = base64_decode(text);
  std::uint64_t n = 0;
  std::memcpy(&n, raw.data(), 8);
  EXPECT_EQ(n + 8, raw.size());
  std::vector<double> v(n / sizeof(T));
  for (std::size_t i = 0; i < v.size(); ++i) {
    T x;
    std::memcpy(&x, raw.data() + 8 + i * sizeof(T), sizeof(T));
    v[i] = static_cast<double>(x);
  }
  return v;
}

std::map<std::string, std::vector<double>> read_vtu(const fs::path& file) {
  const std::string xml = slurp(file);
  std::map<std::string, std::vector<double>> arrays;
  for (auto [name, type] :
       std::vector<std::pair<std::string, std::string>>{{"Points", "Float64"},
                                                        {"connectivity", "Int64"},
                                                        {"offsets", "Int64"},
                                                        {"types", "UInt8"},
                                                        {"faces", "Int64"},
                                                        {"faceoffsets", "Int64"},
                                                        {"volume", "Float64"},
                                                        {"faces_per_cell", "Float64"}}) {
    std::string format;
    const std::string text = array_text(xml, name, &format);
    if (format == "ascii")
      arrays[name] = ascii_values(text);
    else if (type == "Float64")
      arrays[name] = binary_values<double>(text);
    else if (type == "Int64")
      arrays[name] = binary_values<std::int64_t>(text);
    else
      arrays[name] = binary_values<std::uint8_t>(text);
  }
  return arrays;
}

}  // namespace

TEST(ExportVtk, PolyhedraRebuildTheMeshCellsAsciiAndBase64) {
  const PolyMesh m = test::hex_block(2, 2, 2, {1, 2, 3}, {1000, 2000, 0});
  const auto volumes = polymesh_cell_volumes(m);
  std::vector<double> faces_per_cell(m.cell_count, 6.0);
  const fs::path dir = test::fresh_dir("vtk");
  write_vtu(m, {{"volume", volumes}, {"faces_per_cell", faces_per_cell}}, dir / "a.vtu",
            VtkEncoding::ascii);
  write_vtu(m, {{"volume", volumes}, {"faces_per_cell", faces_per_cell}}, dir / "b.vtu",
            VtkEncoding::base64);
  const auto a = read_vtu(dir / "a.vtu");
  const auto b = read_vtu(dir / "b.vtu");
  for (const auto& [name, values] : a) EXPECT_EQ(values, b.at(name)) << name;

  ASSERT_EQ(a.at("types"), std::vector<double>(8, 42.0));
  ASSERT_EQ(a.at("Points").size(), 27u * 3);
  EXPECT_EQ(a.at("Points")[0], 1000.0);
  EXPECT_EQ(a.at("volume"), volumes);
  // Rebuild each polyhedron from the face stream as a VTK reader does.
  const auto& faces = a.at("faces");
  const auto& fo = a.at("faceoffsets");
  const auto& pts = a.at("Points");
  std::size_t pos = 0;
  for (std::size_t c = 0; c < 8; ++c) {
    const int nfaces = static_cast<int>(faces[pos++]);
    EXPECT_EQ(nfaces, 6);
    double vol = 0;
    for (int f = 0; f < nfaces; ++f) {
      const int n = static_cast<int>(faces[pos++]);
      auto P = [&](std::size_t k) {
        const auto i = static_cast<std::size_t>(faces[pos + k]);
        return Vec3{pts[3 * i] - 1000, pts[3 * i + 1] - 2000, pts[3 * i + 2]};
      };
      for (int k = 1; k + 1 < n; ++k) vol += dot(P(0), cross(P(k), P(k + 1))) / 6.0;
      pos += static_cast<std::size_t>(n);
    }
    EXPECT_EQ(static_cast<double>(pos), fo[c]) << "faceoffsets marks the end of cell " << c;
    EXPECT_NEAR(vol, 6.0, 1e-12) << "cell " << c << " is not closed and outward";
    EXPECT_EQ(a.at("offsets")[c], 8.0 * (c + 1)) << "8 distinct points per hexahedron";
  }
  fs::remove_all(dir);
}

TEST(ExportVtk, CellArrayOfWrongLengthIsRefusedWithoutAFile) {
  const PolyMesh m = test::hex_block(2, 1, 1);
  const fs::path dir = test::fresh_dir("vtk_bad");
  EXPECT_THROW(write_vtu(m, {{"volume", {1.0}}}, dir / "m.vtu"), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "m.vtu"));
  PolyMesh broken = m;
  broken.points[0].x = std::nan("");
  EXPECT_THROW(write_vtu(broken, {}, dir / "m.vtu"), PolyMeshError);
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}
