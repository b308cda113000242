// The limit (issue 7): CGAL's bare Delaunay_triangulation_3 insertion of a
// case's final site set, the least any Delaunay-dual Voronoi mesher can
// spend on those sites. tests/bench/compare/compare.py divides the whole
// pipeline's wall time by it.
//
//   build/bench/bench_limit_bench OUTDIR/sites.csv [repeats=3]
//
// sites.csv is what `urbanvoro mesh --stop-after seeds` writes. Prints JSON:
// {"sites": n, "seconds": best wall time of the insertion, "finite_cells": c}.
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

// x,y,z,kind,triangle,patch; the header line names the columns.
bool read_sites(const char* file, std::vector<K::Point_3>& out, std::string& error) {
  std::ifstream in(file);
  if (!in) {
    error = std::string("cannot open ") + file;
    return false;
  }
  std::string line;
  std::getline(in, line);
  if (line.rfind("x,y,z", 0) != 0) {
    error = std::string(file) + ":1: expected the header x,y,z,kind,triangle,patch";
    return false;
  }
  std::vector<double> xyz;
  std::size_t n = 1;
  double ox = 0, oy = 0, oz = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    char* end = nullptr;
    const double x = std::strtod(line.c_str(), &end);
    if (*end != ',') break;
    const double y = std::strtod(end + 1, &end);
    if (*end != ',') break;
    const double z = std::strtod(end + 1, &end);
    if (*end != ',') break;
    // National-grid coordinates: insert relative to the first site, as the
    // pipeline works in a local frame.
    if (out.empty()) ox = x, oy = y, oz = z;
    out.emplace_back(x - ox, y - oy, z - oz);
  }
  if (in.bad() || !in.eof()) {
    error = std::string(file) + ":" + std::to_string(n) + ": expected three numbers";
    return false;
  }
  return !out.empty() || (error = std::string(file) + ": no sites", false);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_limit_bench SITES.csv [repeats]\n");
    return 2;
  }
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  std::vector<K::Point_3> points;
  std::string error;
  if (!read_sites(argv[1], points, error)) {
    std::fprintf(stderr, "error: %s\n", error.c_str());
    return 2;
  }
  double best = 1e300;
  std::size_t cells = 0;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    CGAL::Delaunay_triangulation_3<K> dt(points.begin(), points.end());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    cells = dt.number_of_finite_cells();
    best = std::min(best, s);
  }
  std::printf("{\"sites\": %zu, \"seconds\": %.6f, \"finite_cells\": %zu, \"repeats\": %d}\n",
              points.size(), best, cells, repeats);
  return 0;
}
