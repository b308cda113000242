// urbanvoro-crop: cuts an axis-aligned box out of an assembled domain
// (`urbanvoro assemble` output), so the end-to-end tests can mesh real city
// geometry (Delft) at a size that fits CI. City4CFD's domains are boxes, so
// a crop is again a City4CFD-like domain: the box sides cut through terrain
// and buildings and become the Side_0..3 / Top patches (named as City4CFD
// numbers them: Side_0 at y min, Side_1 at x max, Side_2 at y max, Side_3 at
// x min), every other face keeps the patch of the input face it lies on.
//
//   urbanvoro-crop DOMAIN.obj -o CROP.obj --box XMIN YMIN ZMIN XMAX YMAX ZMAX
//                  [--snap TOLERANCE]
//
// The cut leaves edges as short as the distance between a box plane and the
// nearest input vertex; like assembly (core/assemble), the result is cleaned
// by collapsing short edges and snapping to the tolerance (default 0.1 m,
// assembly's), so it is the kind of surface `mesh` sees on the full domain.
// Keep the box planes some decimetres off building walls: a plane that
// grazes a wall (centimetres off it, nearly parallel) leaves a sliver of
// fluid that refinement does not cover (measured: crop [-100,-20]x[-20,60]
// stalled with 50 uncovered triangles, 25 of them at x = -100, y = 24.6).
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/clip.h>
#include <CGAL/Polygon_mesh_processing/triangulate_faces.h>
#include <CGAL/Surface_mesh.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "core/assemble/assemble.h"
#include "core/domain/domain.h"
#include "core/io/read.h"
#include "core/util/deterministic_heap.h"

namespace PMP = CGAL::Polygon_mesh_processing;
using EK = CGAL::Exact_predicates_exact_constructions_kernel;
using IK = CGAL::Exact_predicates_inexact_constructions_kernel;
using ExactMesh = CGAL::Surface_mesh<EK::Point_3>;

namespace {

using namespace urbanvoro;

struct Args {
  std::string input, output;
  double box[6] = {0, 0, 0, 0, 0, 0};
  double snap = 0.1;
};

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr,
               "urbanvoro-crop: %s\nusage: urbanvoro-crop DOMAIN.obj -o CROP.obj --box XMIN YMIN "
               "ZMIN XMAX YMAX ZMAX [--snap TOLERANCE]\n",
               why.c_str());
  std::exit(2);
}

Args parse(int argc, char** argv) {
  Args a;
  bool have_box = false;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    if (s == "-o" && i + 1 < argc) {
      a.output = argv[++i];
    } else if (s == "--box" && i + 6 < argc) {
      for (double& v : a.box) v = std::atof(argv[++i]);
      have_box = true;
    } else if (s == "--snap" && i + 1 < argc) {
      a.snap = std::atof(argv[++i]);
    } else if (!s.empty() && s[0] != '-' && a.input.empty()) {
      a.input = s;
    } else {
      usage("unexpected argument '" + s + "'");
    }
  }
  if (a.input.empty() || a.output.empty() || !have_box) usage("missing input, -o or --box");
  for (int k = 0; k < 3; ++k)
    if (!(a.box[k] < a.box[k + 3])) usage("--box: each minimum must be below its maximum");
  return a;
}

// Which box plane a face of the clipped mesh lies in (its centroid on the
// plane and its normal along the plane's axis), as the patch name City4CFD
// gives that side; empty when the face lies on none.
std::string box_side(const Vec3& c, const Vec3& n, const double* box, double eps) {
  const Vec3 u = normalized(n);
  if (std::abs(c.y - box[1]) < eps && std::abs(u.y) > 0.999) return "Side_0";
  if (std::abs(c.x - box[3]) < eps && std::abs(u.x) > 0.999) return "Side_1";
  if (std::abs(c.y - box[4]) < eps && std::abs(u.y) > 0.999) return "Side_2";
  if (std::abs(c.x - box[0]) < eps && std::abs(u.x) > 0.999) return "Side_3";
  if (std::abs(c.z - box[5]) < eps && std::abs(u.z) > 0.999) return "Top";
  if (std::abs(c.z - box[2]) < eps && std::abs(u.z) > 0.999) return "Bottom";
  return {};
}

int run(const Args& args) {
  const TriangleSoup in = read_surface({args.input});
  // The box in the soup's local coordinates.
  double box[6];
  for (int k = 0; k < 6; ++k)
    box[k] = args.box[k] - (k % 3 == 0 ? in.origin.x : k % 3 == 1 ? in.origin.y : in.origin.z);

  ExactMesh mesh;
  std::vector<ExactMesh::Vertex_index> vid;
  vid.reserve(in.points.size());
  for (const Vec3& p : in.points) vid.push_back(mesh.add_vertex(EK::Point_3(p.x, p.y, p.z)));
  for (const Triangle& t : in.triangles)
    if (mesh.add_face(vid[t[0]], vid[t[1]], vid[t[2]]) == ExactMesh::null_face())
      throw std::runtime_error(args.input + ": not a 2-manifold surface (assemble it first)");
  // Exact constructions: the cut points are exact, so the box planes hold
  // exactly and the classification below is unambiguous.
  const EK::Iso_cuboid_3 cuboid(EK::Point_3(box[0], box[1], box[2]),
                                EK::Point_3(box[3], box[4], box[5]));
  if (!PMP::clip(mesh, cuboid, CGAL::parameters::clip_volume(true)))
    throw std::runtime_error("clipping failed (CGAL PMP::clip)");
  PMP::triangulate_faces(mesh);

  // The patch of every other face: the input face it lies on (closest to
  // its centroid).
  std::vector<IK::Triangle_3> input_triangles;
  input_triangles.reserve(in.triangles.size());
  for (const Triangle& t : in.triangles) {
    auto P = [&](std::uint32_t v) {
      return IK::Point_3(in.points[v].x, in.points[v].y, in.points[v].z);
    };
    input_triangles.emplace_back(P(t[0]), P(t[1]), P(t[2]));
  }
  using Primitive = CGAL::AABB_triangle_primitive<IK, std::vector<IK::Triangle_3>::iterator>;
  CGAL::AABB_tree<CGAL::AABB_traits<IK, Primitive>> tree(input_triangles.begin(),
                                                         input_triangles.end());
  tree.accelerate_distance_queries();

  TriangleSoup out;
  out.origin = in.origin;
  out.source_files = {args.input};
  std::vector<std::uint32_t> index(mesh.number_of_vertices() + mesh.number_of_removed_vertices(),
                                   ~0u);
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    index[v] = static_cast<std::uint32_t>(out.points.size());
    out.points.push_back({CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())});
  }
  const double eps =
      1e-9 * (std::abs(box[3] - box[0]) + std::abs(box[4] - box[1]) + std::abs(box[5] - box[2]));
  std::size_t unmatched = 0;
  for (auto f : mesh.faces()) {
    Triangle t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) t[k++] = index[v];
    const Vec3 &a = out.points[t[0]], &b = out.points[t[1]], &c = out.points[t[2]];
    const Vec3 centroid = (a + b + c) / 3.0;
    std::string patch = box_side(centroid, cross(b - a, c - a), box, eps);
    if (patch.empty()) {
      const auto hit =
          tree.closest_point_and_primitive(IK::Point_3(centroid.x, centroid.y, centroid.z));
      const std::size_t face = static_cast<std::size_t>(hit.second - input_triangles.begin());
      if (std::sqrt(CGAL::to_double(CGAL::squared_distance(
              hit.first, IK::Point_3(centroid.x, centroid.y, centroid.z)))) > eps)
        ++unmatched;
      patch = in.patch_names[in.triangle_patch[face]];
    }
    out.triangles.push_back(t);
    out.triangle_patch.push_back(out.patch_index(patch));
    out.triangle_source.push_back({});
  }
  if (unmatched > 0)
    throw std::runtime_error(std::to_string(unmatched) +
                             " clipped faces lie neither on the box nor on an input face");

  // The clean-up assembly applies to its own result (core/assemble): the
  // cut's short edges and the details below the snap tolerance.
  ValidationOptions validation;
  ValidationResult valid = validate(out, validation);
  if (!valid.valid()) throw std::runtime_error("the clipped domain does not validate");
  std::vector<char> is_building(out.patch_names.size(), 0);
  for (std::size_t p = 0; p < out.patch_names.size(); ++p)
    is_building[p] = out.patch_names[p].rfind("Buildings", 0) == 0;
  BoundingBox bbox;
  for (const Vec3& p : out.points) bbox.add(p);
  const CollapseReport collapse = collapse_short_edges(out, 1e-4 * bbox.diagonal(), 30.0,
                                                       validation, nullptr, 1e-6 * bbox.diagonal());
  SnapReport snap;
  if (args.snap > 0)
    snap = snap_to_tolerance(out, args.snap, 30.0, is_building, validation, &valid);
  valid = validate(out, validation);
  if (!valid.valid()) throw std::runtime_error("the cleaned crop does not validate");
  // Drop points no face uses any more (collapses and snapping leave them).
  {
    std::vector<std::uint32_t> remap(out.points.size(), ~0u);
    std::vector<Vec3> points;
    for (Triangle& t : out.triangles)
      for (auto& v : t) {
        if (remap[v] == ~0u) {
          remap[v] = static_cast<std::uint32_t>(points.size());
          points.push_back(out.points[v]);
        }
        v = remap[v];
      }
    out.points = std::move(points);
  }
  write_domain_obj(out, args.output,
                   "urbanvoro-crop of " + args.input + " to a box (tests/e2e/e2e_crop_domain.cpp)");
  std::printf(
      "crop: %zu triangles, volume %.9g; collapsed %zu edges; snapped: %zu merged, %zu "
      "onto edges, %zu faces removed%s\n",
      out.triangles.size(), valid.domain.enclosed_volume, collapse.collapsed, snap.vertices_merged,
      snap.vertices_onto_edges, snap.faces_removed, snap.reverted ? " (snapping reverted)" : "");
  for (std::size_t p = 0; p < out.patch_names.size(); ++p) {
    std::size_t n = 0;
    for (auto q : out.triangle_patch) n += q == p;
    std::printf("  %s %zu\n", out.patch_names[p].c_str(), n);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) try {
  const Args args = parse(argc, argv);
  // One thread, as assembly (core/assemble/assemble.cpp): the validations
  // inside snapping search on TBB's threads, and CGAL breaks ties by memory
  // address, so with several threads the crop came out differently from
  // run to run (2 484 or 2 486 triangles for the same box); and on a heap of
  // its own (core/util/deterministic_heap.h), so the crop does not depend on
  // the paths' lengths either.
  tbb::task_arena one_thread(1);
  return one_thread.execute([&] {
    DeterministicHeapScope heap;
    return run(args);
  });
} catch (const std::exception& e) {
  std::fprintf(stderr, "urbanvoro-crop: %s\n", e.what());
  return 1;
}
