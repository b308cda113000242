// Interior sampling's fast evaluation (core/seeds/interior.cpp: the
// exclusion grids' bricks and reach, the sizing field evaluated only where it
// can decide an outcome, the point-in-domain answers it can be sure of) must
// place the same sites as the straightforward evaluation
// (InteriorTuning::reference_evaluation): the same points, bit for bit, in the
// same order, with the same statistics — every mesh built from them stays
// as it was. Checked on refined sample domains and, for each interior method
// and the vertex sites, on the conforming icosphere.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "core/config/case_file.h"
#include "core/domain/domain.h"
#include "core/pipeline/pipeline.h"
#include "core/refine/refiner.h"
#include "core/seeds/interior.h"
#include "tests/unit/voronoi_fixtures.h"

namespace urbanvoro {
namespace {

struct Sampled {
  std::vector<Vec3> sites;
  std::vector<std::int32_t> site_vertex;
  InteriorStats stats;
};

Sampled sample(const RefinedSurface& surface, const std::vector<SeedPair>& seeds,
               const InteriorParams& params, std::uint64_t random_seed, InteriorTuning tuning,
               bool reference) {
  tuning.reference_evaluation = reference;
  Sampled s;
  s.sites =
      sample_interior(surface, seeds, params, random_seed, tuning, &s.stats, {}, &s.site_vertex);
  return s;
}

/// The fast and the reference evaluation agree site for site (and are not
/// trivially empty).
void expect_same(const RefinedSurface& surface, const std::vector<SeedPair>& seeds,
                 const InteriorParams& params, std::uint64_t random_seed,
                 const InteriorTuning& tuning, const std::string& what) {
  SCOPED_TRACE(what);
  const Sampled fast = sample(surface, seeds, params, random_seed, tuning, false);
  const Sampled ref = sample(surface, seeds, params, random_seed, tuning, true);
  ASSERT_GT(ref.sites.size(), 10u);
  ASSERT_EQ(fast.sites.size(), ref.sites.size());
  for (std::size_t i = 0; i < ref.sites.size(); ++i)
    ASSERT_EQ(std::memcmp(&fast.sites[i], &ref.sites[i], sizeof(Vec3)), 0)
        << "site " << i << ": fast (" << fast.sites[i].x << ", " << fast.sites[i].y << ", "
        << fast.sites[i].z << "), reference (" << ref.sites[i].x << ", " << ref.sites[i].y << ", "
        << ref.sites[i].z << ")";
  EXPECT_EQ(fast.site_vertex, ref.site_vertex);
  EXPECT_EQ(fast.stats.candidates, ref.stats.candidates);
  EXPECT_EQ(fast.stats.rejected_outside_domain, ref.stats.rejected_outside_domain);
  EXPECT_EQ(fast.stats.rejected_in_sphere, ref.stats.rejected_in_sphere);
  EXPECT_EQ(fast.stats.rejected_too_close, ref.stats.rejected_too_close);
  EXPECT_EQ(fast.stats.transition_sites, ref.stats.transition_sites);
  EXPECT_EQ(fast.stats.lattice_sites, ref.stats.lattice_sites);
  EXPECT_EQ(fast.stats.vertex_sites, ref.stats.vertex_sites);
  EXPECT_EQ(fast.stats.far_spacing, ref.stats.far_spacing);
}

struct Refined {
  CaseConfig config;
  std::shared_ptr<const RefinementSnapshot> snapshot;
};

/// The sample loaded, validated and refined as `urbanvoro mesh` does.
Refined refine(const std::string& path) {
  Refined r;
  r.config = load_case_or_input(path);
  ValidationResult v = validate(load_stage(r.config));
  EXPECT_TRUE(v.valid()) << path;
  Refiner refiner(v.domain, r.config);
  refiner.run(r.config.limits.max_iterations);
  r.snapshot = refiner.snapshot();
  return r;
}

struct Sample {
  const char* path;
  bool every_method;  // also each interior method at automatic spacing
};

class SeedsInteriorExact : public ::testing::TestWithParam<Sample> {};

TEST_P(SeedsInteriorExact, FastEvaluationPlacesTheReferenceSites) {
  const std::string path = GetParam().path;
  const Refined r = refine((path.rfind("assets/", 0) == 0 ? std::string(URBANVORO_SOURCE_DIR)
                                                          : std::string(URBANVORO_DATA_DIR)) +
                           "/" + path);
  const RefinedSurface& surface = r.snapshot->surface;
  ASSERT_FALSE(r.snapshot->seed_pairs.empty());
  // The case's own settings (what `mesh` samples), then each method.
  expect_same(surface, r.snapshot->seed_pairs, r.config.interior, r.config.random_seed, {},
              path + " as the case says");
  if (!GetParam().every_method) return;
  for (const InteriorMethod m :
       {InteriorMethod::lattice, InteriorMethod::graded, InteriorMethod::random}) {
    InteriorParams p = r.config.interior;
    p.method = m;
    p.spacing = 0;  // automatic
    expect_same(surface, r.snapshot->seed_pairs, p, 3, {},
                path + " method " + std::to_string(static_cast<int>(m)));
  }
}

INSTANTIATE_TEST_SUITE_P(Samples, SeedsInteriorExact,
                         ::testing::Values(Sample{"city4cfd/single_building.obj", true},
                                           // the largest (35 000 sites): its own settings only
                                           Sample{"plc/oblong.off", false},
                                           Sample{"city4cfd/block_3x3_water.obj", false},
                                           Sample{"assets/samples/two_buildings/case.json", true}),
                         [](const ::testing::TestParamInfo<Sample>& info) {
                           std::string name = info.param.path;
                           name = name.substr(name.find_last_of('/') + 1);
                           name = name.substr(0, name.find('.'));
                           return name == "case" ? std::string("two_buildings") : name;
                         });

// Vertex sites, matched seed spacing (the grading pass's resampling) and a
// coarse far field on the conforming icosphere: each is another path through
// the same tests.
TEST(SeedsInteriorExactIcosphere, VertexSitesSeedSpacingAndMethods) {
  const RefinedSurface surface = test::conforming_icosphere(3, 10.0);
  const std::vector<SeedPair> seeds = test::all_seed_pairs(surface);
  InteriorTuning tuning;
  tuning.vertex_sites = true;
  for (const InteriorMethod m :
       {InteriorMethod::lattice, InteriorMethod::graded, InteriorMethod::random}) {
    InteriorParams p;
    p.method = m;
    expect_same(surface, seeds, p, 7, tuning, "vertex sites, method " + std::to_string(int(m)));
    p.spacing = 4.0;
    expect_same(surface, seeds, p, 7, {}, "spacing 4, method " + std::to_string(int(m)));
  }
  InteriorTuning matched;
  const std::vector<double> hs = seed_surface_spacing(surface, seeds);
  for (std::size_t i = 0; i < hs.size(); ++i)
    matched.seed_spacing.push_back(hs[i] * (i % 3 == 0 ? 0.5 : 1.5));
  expect_same(surface, seeds, {}, 11, matched, "matched seed spacing");
}

}  // namespace
}  // namespace urbanvoro
