#include "core/export/vtk_writer.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "core/export/number_format.h"
#include "core/export/polymesh_writer.h"
#include "core/util/atomic_file.h"

namespace urbanvoro {
namespace {

const char kBase64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

void append_base64(std::string& out, const unsigned char* data, std::size_t n) {
  std::size_t i = 0;
  for (; i + 2 < n; i += 3) {
    const unsigned v = (data[i] << 16) | (data[i + 1] << 8) | data[i + 2];
    out += kBase64[(v >> 18) & 63];
    out += kBase64[(v >> 12) & 63];
    out += kBase64[(v >> 6) & 63];
    out += kBase64[v & 63];
  }
  if (i < n) {
    const unsigned v = (data[i] << 16) | (i + 1 < n ? data[i + 1] << 8 : 0);
    out += kBase64[(v >> 18) & 63];
    out += kBase64[(v >> 12) & 63];
    out += i + 1 < n ? kBase64[(v >> 6) & 63] : '=';
    out += '=';
  }
}

class ArrayWriter {
 public:
  ArrayWriter(AtomicFileWriter& out, VtkEncoding enc) : out_(out), enc_(enc) {}

  template <class T>
  void array(const char* type, const std::string& name, int components, const std::vector<T>& v) {
    std::string s = "        <DataArray type=\"";
    s += type;
    s += "\" Name=\"" + name + "\"";
    if (components > 1) s += " NumberOfComponents=\"" + std::to_string(components) + "\"";
    s += enc_ == VtkEncoding::ascii ? " format=\"ascii\">\n" : " format=\"binary\">\n";
    if (enc_ == VtkEncoding::ascii) {
      std::size_t k = 0;
      for (const T& x : v) {
        append_number(s, x);
        s += (++k % 12 == 0) ? '\n' : ' ';
        if (s.size() > (1u << 16)) {
          out_ << s;
          s.clear();
        }
      }
    } else {
      // Header and data are encoded as one stream; the header is the byte count.
      std::vector<unsigned char> bytes(sizeof(std::uint64_t) + v.size() * sizeof(T));
      const std::uint64_t nbytes = v.size() * sizeof(T);
      std::memcpy(bytes.data(), &nbytes, sizeof nbytes);
      if (!v.empty()) std::memcpy(bytes.data() + sizeof nbytes, v.data(), nbytes);
      append_base64(s, bytes.data(), bytes.size());
    }
    s += "\n        </DataArray>\n";
    out_ << s;
  }

 private:
  AtomicFileWriter& out_;
  VtkEncoding enc_;
};

}  // namespace

void write_vtu(const PolyMesh& m, const std::vector<VtkCellArray>& cell_data,
               const std::filesystem::path& file, VtkEncoding encoding) {
  validate_polymesh(m);
  const std::size_t nc = m.cell_count, nf = m.face_count(), ni = m.internal_face_count();
  for (const auto& a : cell_data)
    if (a.values.size() != nc)
      throw std::invalid_argument("cell array '" + a.name + "' has " +
                                  std::to_string(a.values.size()) + " values for " +
                                  std::to_string(nc) + " cells");

  // Faces of each cell (compressed rows), outward from the cell.
  std::vector<std::uint32_t> start(nc + 1, 0);
  for (std::size_t f = 0; f < nf; ++f) {
    ++start[m.owner[f] + 1];
    if (f < ni) ++start[m.neighbour[f] + 1];
  }
  for (std::size_t c = 0; c < nc; ++c) start[c + 1] += start[c];
  std::vector<std::int64_t> cell_faces(start[nc]);  // face index, ~f when reversed
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t f = 0; f < nf; ++f) {
      cell_faces[fill[m.owner[f]]++] = static_cast<std::int64_t>(f);
      if (f < ni) cell_faces[fill[m.neighbour[f]]++] = ~static_cast<std::int64_t>(f);
    }
  }

  std::vector<std::int64_t> connectivity, offsets, faces, faceoffsets;
  offsets.reserve(nc);
  faceoffsets.reserve(nc);
  std::vector<std::uint32_t> cell_points;
  for (std::size_t c = 0; c < nc; ++c) {
    cell_points.clear();
    faces.push_back(start[c + 1] - start[c]);
    for (std::uint32_t k = start[c]; k < start[c + 1]; ++k) {
      const std::int64_t code = cell_faces[k];
      const std::size_t f = static_cast<std::size_t>(code >= 0 ? code : ~code);
      const std::uint32_t b = m.face_offsets[f], e = m.face_offsets[f + 1];
      faces.push_back(e - b);
      if (code >= 0) {
        for (std::uint32_t i = b; i < e; ++i) faces.push_back(m.face_points[i]);
      } else {
        for (std::uint32_t i = e; i > b; --i) faces.push_back(m.face_points[i - 1]);
      }
      cell_points.insert(cell_points.end(), m.face_points.begin() + b, m.face_points.begin() + e);
    }
    std::sort(cell_points.begin(), cell_points.end());
    cell_points.erase(std::unique(cell_points.begin(), cell_points.end()), cell_points.end());
    connectivity.insert(connectivity.end(), cell_points.begin(), cell_points.end());
    offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
    faceoffsets.push_back(static_cast<std::int64_t>(faces.size()));
  }
  std::vector<double> xyz;
  xyz.reserve(3 * m.points.size());
  for (const auto& p : m.points) {
    const Vec3 u = p + m.origin;
    xyz.insert(xyz.end(), {u.x, u.y, u.z});
  }

  AtomicFileWriter out(file);
  out << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\""
         " header_type=\"UInt64\">\n  <UnstructuredGrid>\n"
      << "    <Piece NumberOfPoints=\"" + std::to_string(m.points.size()) + "\" NumberOfCells=\"" +
             std::to_string(nc) + "\">\n";
  ArrayWriter w(out, encoding);
  out << "      <Points>\n";
  w.array("Float64", "Points", 3, xyz);
  out << "      </Points>\n      <Cells>\n";
  w.array("Int64", "connectivity", 1, connectivity);
  w.array("Int64", "offsets", 1, offsets);
  w.array("UInt8", "types", 1, std::vector<std::uint8_t>(nc, 42));  // VTK_POLYHEDRON
  w.array("Int64", "faces", 1, faces);
  w.array("Int64", "faceoffsets", 1, faceoffsets);
  out << "      </Cells>\n";
  if (!cell_data.empty()) {
    out << "      <CellData>\n";
    for (const auto& a : cell_data) w.array("Float64", a.name, 1, a.values);
    out << "      </CellData>\n";
  }
  out << "    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  out.commit();
}

}  // namespace urbanvoro
