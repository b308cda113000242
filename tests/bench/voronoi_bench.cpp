// Voronoi stage per million cells: Delaunay + dual (build_voronoi_dual),
// then the ASCII polyMesh export (write_polymesh), against bare CGAL
// Delaunay_triangulation_3 insertion of the same points, each measured in
// its own forked child so peak memory (getrusage ru_maxrss) belongs to that
// step alone. CPU seconds are those of the measured step (all threads): on
// a shared, loaded machine they move less than wall seconds.
//
//   build/bench/voronoi_bench [million_cells=1] [threads=1] [keep_dir|-]
//                             [parallel_insertion_threads=4]
//
// With keep_dir the meshes stay in keep_dir/random and keep_dir/lattice, so
// two builds' outputs can be compared byte for byte. The last argument is
// VoronoiOptions::parallel_insertion_threads: from that many threads on the
// insertion uses CGAL's Parallel_tag triangulation (2: try it on two).
//
// Reference (issue 4): the VoroCrust prototype needed ~110 s and 3.7 GB per
// million cells for its cell extraction alone.
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <random>
#include <string>

#include "core/export/polymesh_writer.h"
#include "core/voronoi/build_voronoi.h"

namespace {

using urbanvoro::DualSites;
using urbanvoro::Vec3;

struct Measure {
  double seconds = 0, peak_mb = 0, extra = 0, cpu_seconds = 0;
  double step_cpu = 0, export_seconds = 0, export_cpu = 0;
};

double cpu_now() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_utime.tv_sec + 1e-6 * ru.ru_utime.tv_usec + ru.ru_stime.tv_sec +
         1e-6 * ru.ru_stime.tv_usec;
}

// Filled by the work in the child, sent back with its Measure.
double g_step_cpu = 0, g_export_seconds = 0, g_export_cpu = 0;

// Runs `work` in a child process; it returns seconds and an extra figure.
Measure in_child(const std::function<std::pair<double, double>()>& work) {
  int fd[2];
  std::fflush(stdout);  // the child must not repeat buffered output
  if (pipe(fd) != 0) std::abort();
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    const auto [s, extra] = work();
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    const double cpu = ru.ru_utime.tv_sec + 1e-6 * ru.ru_utime.tv_usec + ru.ru_stime.tv_sec +
                       1e-6 * ru.ru_stime.tv_usec;
    Measure m{s, ru.ru_maxrss / 1024.0, extra, cpu, g_step_cpu, g_export_seconds, g_export_cpu};
    if (write(fd[1], &m, sizeof m) != sizeof m) _exit(2);
    _exit(0);
  }
  close(fd[1]);
  Measure m;
  if (read(fd[0], &m, sizeof m) != sizeof m) m.seconds = -1;
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return m;
}

// Random sites in the unit cube; cells are those in [0.05, 0.95]^3 (72.9%).
DualSites random_sites(std::size_t cells) {
  const std::size_t n = static_cast<std::size_t>(cells / 0.729);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  DualSites s;
  s.points.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 p{u(rng), u(rng), u(rng)};
    s.points.push_back(p);
    const bool in =
        p.x > 0.05 && p.x < 0.95 && p.y > 0.05 && p.y < 0.95 && p.z > 0.05 && p.z < 0.95;
    s.inside.push_back(in);
    s.triangle.push_back(-1);
    s.patch.push_back(0);
  }
  return s;
}

// A lattice: every Voronoi vertex is 8-fold cospherical (worst case for
// the merging), cells are the inner (k-2)^3 sites.
DualSites lattice_sites(std::size_t cells) {
  const int k = static_cast<int>(std::cbrt(double(cells))) + 2;
  DualSites s;
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j)
      for (int l = 0; l < k; ++l) {
        s.points.push_back({0.1 * i, 0.1 * j, 0.1 * l});
        s.inside.push_back(i > 0 && j > 0 && l > 0 && i < k - 1 && j < k - 1 && l < k - 1);
        s.triangle.push_back(-1);
        s.patch.push_back(0);
      }
  return s;
}

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

const char* g_keep_dir = nullptr;
int g_parallel_insertion_threads = urbanvoro::VoronoiOptions().parallel_insertion_threads;

void run(const char* name, const DualSites& s, int threads) {
  std::size_t cells = 0;
  for (auto i : s.inside) cells += i;
  const double per = 1e6 / double(cells);
  const Measure bare = in_child([&] {
    using K = CGAL::Exact_predicates_inexact_constructions_kernel;
    std::vector<K::Point_3> pts;
    pts.reserve(s.points.size());
    for (const Vec3& p : s.points) pts.emplace_back(p.x, p.y, p.z);
    const double t0 = now(), c0 = cpu_now();
    CGAL::Delaunay_triangulation_3<K> dt(pts.begin(), pts.end());
    g_step_cpu = cpu_now() - c0;
    return std::make_pair(now() - t0, double(dt.number_of_finite_cells()));
  });
  const Measure ours = in_child([&] {
    // The export's parallel formatting runs on as many threads as the dual.
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                              static_cast<std::size_t>(threads));
    urbanvoro::VoronoiOptions o;
    o.threads = threads;
    o.parallel_insertion_threads = g_parallel_insertion_threads;
    urbanvoro::VoronoiStats st;
    const double t0 = now(), c0 = cpu_now();
    const urbanvoro::PolyMesh m = urbanvoro::build_voronoi_dual(s, {"boundary"}, nullptr, o, &st);
    const double total = now() - t0;
    g_step_cpu = cpu_now() - c0;
    const std::filesystem::path dir = g_keep_dir
                                          ? std::filesystem::path(g_keep_dir) / name
                                          : std::filesystem::temp_directory_path() /
                                                ("voronoi_bench_" + std::to_string(getpid()));
    const double t1 = now(), c1 = cpu_now();
    urbanvoro::write_polymesh(m, dir);
    g_export_seconds = now() - t1;
    g_export_cpu = cpu_now() - c1;
    if (!g_keep_dir) std::filesystem::remove_all(dir);
    std::printf(
        "  %s: %zu cells, %zu faces, %zu points; delaunay %.2f s, dual %.2f s, "
        "short edges %zu, tiny faces %zu; short-edge pass: %zu below threshold, %zu collapsed, "
        "%zu points merged\n",
        name, m.cell_count, m.face_count(), m.points.size(), st.delaunay_seconds, st.dual_seconds,
        st.short_edges, st.tiny_faces, st.short_edge_cleanup.edges_below_threshold,
        st.short_edge_cleanup.edges_collapsed, st.short_edge_cleanup.points_merged);
    std::printf("  %s phases (wall s):", name);
    for (const auto& [phase, seconds] : st.phase_seconds)
      std::printf(" %s %.3f", phase.c_str(), seconds);
    std::printf("; export %.3f\n", g_export_seconds);
    std::printf("  %s phases (cpu s):", name);
    for (const auto& [phase, seconds] : st.phase_cpu_seconds)
      std::printf(" %s %.3f", phase.c_str(), seconds);
    std::printf("; export %.3f\n", g_export_cpu);
    std::fflush(stdout);
    return std::make_pair(total, st.delaunay_seconds);
  });
  std::printf("%s (%zu sites, %zu cells, threads %d, parallel insertion from %d threads)\n", name,
              s.points.size(), cells, threads, g_parallel_insertion_threads);
  // Wall and CPU time of the measured step; CPU counts every thread.
  std::printf(
      "  bare CGAL Delaunay:      %7.2f s wall %7.2f s cpu  %7.0f MB peak   (per 1M cells: "
      "%.2f s)\n",
      bare.seconds, bare.step_cpu, bare.peak_mb, bare.seconds * per);
  std::printf(
      "  build_voronoi_dual:      %7.2f s wall %7.2f s cpu  %7.0f MB peak   (per 1M cells: "
      "%.2f s, %.0f MB)\n",
      ours.seconds, ours.step_cpu, ours.peak_mb, ours.seconds * per, ours.peak_mb * per);
  std::printf(
      "  + polyMesh export:       %7.2f s wall %7.2f s cpu                  (per 1M cells: %.2f s; "
      "Voronoi + export %.2f s wall, %.2f s cpu)\n",
      ours.export_seconds, ours.export_cpu, ours.export_seconds * per,
      (ours.seconds + ours.export_seconds) * per, (ours.step_cpu + ours.export_cpu) * per);
  std::printf("  ratio to bare Delaunay:  %7.2f x time, %.2f x memory\n",
              ours.seconds / bare.seconds, ours.peak_mb / bare.peak_mb);
}

}  // namespace

int main(int argc, char** argv) {
  const double millions = argc > 1 ? std::atof(argv[1]) : 1.0;
  const int threads = argc > 2 ? std::atoi(argv[2]) : 1;
  if (argc > 3 && std::string(argv[3]) != "-") g_keep_dir = argv[3];
  if (argc > 4) g_parallel_insertion_threads = std::atoi(argv[4]);
  if (!(millions > 0) || millions > 50) {
    std::fprintf(stderr,
                 "usage: voronoi_bench [million_cells in (0, 50]] [threads] [keep_dir|-] "
                 "[parallel_insertion_threads]\n");
    return 2;
  }
  const auto cells = static_cast<std::size_t>(millions * 1e6);
  run("random", random_sites(cells), threads);
  run("lattice", lattice_sites(cells), threads);
  return 0;
}
