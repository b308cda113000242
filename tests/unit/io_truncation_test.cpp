// A file cut anywhere (an interrupted copy or download) is read or refused
// with an InputError, never anything else (issue 2: "truncated file"). For a
// binary STL every cut must be refused, naming the size mismatch.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "io_test_util.h"

namespace urbanvoro {
namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

template <class Parse>
void every_prefix(const std::string& text, Parse parse, std::size_t& refused) {
  for (std::size_t n = 0; n < text.size(); ++n) {
    try {
      TriangleSoup s = parse(std::string_view(text).substr(0, n));
      ASSERT_FALSE(s.triangles.empty()) << "cut at " << n;
    } catch (const InputError&) {
      ++refused;
    } catch (const std::exception& e) {
      FAIL() << "cut at " << n << ": " << e.what();
    }
  }
}

TEST(IoTruncation, EveryPrefixOfEachFormat) {
  const auto data = test::data_dir();
  std::size_t refused = 0;
  const std::string obj = slurp(data / "city4cfd/box_building_water.obj");
  ASSERT_FALSE(obj.empty());
  every_prefix(
      obj, [](std::string_view t) { return parse_obj(t, "cut.obj"); }, refused);
  const std::string off = slurp(data / "plc/cube.off");
  every_prefix(
      off, [](std::string_view t) { return parse_off(t, "cut.off"); }, refused);
  EXPECT_GT(refused, 0u);

  const std::string stl = slurp(data / "real/seattle_city4cfd_stl/top.stl");
  ASSERT_EQ(stl.size(), 2984u);
  std::size_t stl_refused = 0;
  every_prefix(
      stl, [](std::string_view t) { return parse_stl(t, "cut.stl"); }, stl_refused);
  EXPECT_EQ(stl_refused, stl.size());  // no prefix of a binary STL is a valid one
}

}  // namespace
}  // namespace urbanvoro
