#include "core/config/case_file.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <system_error>

#include "core/util/errors.h"

namespace urbanvoro {

using nlohmann::json;

namespace {

// ---------------------------------------------------------------------------
// Schema: the keys of each section and the ranges of their values. Parsing
// and validate() share these, so a message names the same range whichever
// found the mistake.

const std::vector<std::string> kTopKeys = {
    "input",    "merge_tolerance", "stl_axes", "patch_defaults", "patches", "refinement",
    "interior", "random_seed",     "threads",  "wind",           "assembly"};
const std::vector<std::string> kPatchKeys = {"sharp_angle_deg", "max_triangle_area",
                                             "boundary_type", "boundary_name"};
const std::vector<std::string> kRefinementKeys = {"lipschitz",
                                                  "deep_coverage_alpha",
                                                  "max_iterations",
                                                  "max_shrink_iterations",
                                                  "smoothing_iterations",
                                                  "stagnation_iterations",
                                                  "min_radius_relative",
                                                  "max_triangles"};
const std::vector<std::string> kWindKeys = {
    "enabled",          "flow_direction",   "reference_speed",
    "reference_height", "roughness_length", "kinematic_viscosity",
    "iterations",       "processors",       "patches"};
const std::vector<std::string> kWindPatchKeys = {"role", "roughness_length"};
const std::vector<std::string> kAssemblyKeys = {
    "mode",           "skip_bad_buildings", "collapse_edges_relative", "close_holes_max_edges",
    "snap_tolerance", "touch_offset",       "building_merge_tolerance"};
const std::vector<std::string> kInteriorKeys = {
    "method", "spacing", "density", "graded_iterations", "growth", "grade_to_surface_cells"};

struct Section {
  const char* name;  // as written in the case file; "" for the top level
  const std::vector<std::string>* keys;
};
const Section kSections[] = {{"", &kTopKeys},
                             {"patch_defaults", &kPatchKeys},
                             {"refinement", &kRefinementKeys},
                             {"interior", &kInteriorKeys},
                             {"wind", &kWindKeys},
                             {"assembly", &kAssemblyKeys}};

constexpr double kInf = std::numeric_limits<double>::infinity();

struct RealRange {
  double lo, hi;
  bool lo_open, hi_open;
  bool contains(double v) const {
    return std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
};

struct IntRange {
  std::int64_t lo, hi;
  bool contains(std::int64_t v) const { return v >= lo && v <= hi; }
};

// Number text without trailing noise: 0.1 -> "0.1", 1e-06 -> "1e-06".
std::string number_text(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "infinity" : "-infinity";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.15g", v);
  return buffer;
}

std::string range_text(const RealRange& r) {
  if (r.hi == kInf) return std::string(r.lo_open ? "> " : ">= ") + number_text(r.lo);
  return std::string(r.lo_open ? "(" : "[") + number_text(r.lo) + ", " + number_text(r.hi) +
         (r.hi_open ? ")" : "]");
}

std::string range_text(const IntRange& r) {
  return "[" + std::to_string(r.lo) + ", " + std::to_string(r.hi) + "]";
}

// Ranges (thesis sections in default.json). Iteration limits have sane
// maxima so that a typo like 1e9 does not turn into a run of days.
const RealRange kMergeTolerance{0, kInf, false, false};
const RealRange kSharpAngle{0, 180, true, true};
const RealRange kArea{0, kInf, false, false};
const RealRange kLipschitz{0, 1, false, true};
const RealRange kAlpha{0, 1, true, true};
const RealRange kMinRadiusRelative{0, 1, true, true};
const RealRange kSpacing{0, kInf, false, false};
const RealRange kDensity{0, kInf, false, false};
const RealRange kGrowth{1, 10, true, false};
const IntRange kMaxIterations{1, 1000000};
const IntRange kMaxShrinkIterations{1, 1000000};
const IntRange kSmoothingIterations{0, 1000};
const IntRange kStagnationIterations{1, 1000000};
const IntRange kMaxTriangles{100, 1000000000};
const IntRange kGradedIterations{1, 1000};
const IntRange kThreads{0, 4096};
const RealRange kReferenceSpeed{0, 100, true, false};
const RealRange kReferenceHeight{0, kInf, true, false};
const RealRange kRoughnessLength{0, kInf, true, false};
const RealRange kPatchRoughness{0, kInf, false, false};
const RealRange kViscosity{0, kInf, true, false};
const IntRange kWindIterations{1, 1000000};
const IntRange kProcessors{1, 4096};
const RealRange kCollapseRelative{0, 0.01, false, false};
const IntRange kCloseHolesMaxEdges{0, 100000};
const RealRange kSnapTolerance{0, kInf, false, false};
// The CLI's ranges (app/cli/cmd_assemble.cpp): beyond them the "repair"
// would visibly change the buildings.
const RealRange kTouchOffset{0, 0.1, false, false};
const RealRange kBuildingMerge{0, 1, false, false};

const std::vector<std::string> kInteriorMethods = {"random", "graded", "lattice"};
const std::vector<std::string> kStlAxes = {"z_up", "y_up"};
// In AssemblyMode order.
const std::vector<std::string> kAssemblyModes = {"auto", "on", "off"};
// In WindRole order.
const std::vector<std::string> kWindRoles = {"auto",     "inlet",      "outlet",     "slip",
                                             "symmetry", "rough_wall", "smooth_wall"};

// ---------------------------------------------------------------------------
// Messages.

std::string join(const std::vector<std::string>& items, const char* separator = ", ") {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? separator : "") + items[i];
  return out;
}

std::string quoted_list(const std::vector<std::string>& items) {
  std::vector<std::string> q;
  for (const auto& s : items) q.push_back("\"" + s + "\"");
  return join(q, " | ");
}

// RFC 6901 escaping of one reference token.
std::string pointer_token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

std::string child(const std::string& path, const std::string& key) {
  return path + "/" + pointer_token(key);
}

std::string type_of(const json& v) {
  switch (v.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::string:
      return "a string";
    case json::value_t::array:
      return "an array";
    case json::value_t::object:
      return "an object";
    case json::value_t::number_float:
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
      return "a number";
    default:
      return "an unsupported value";
  }
}

// The offending value as the user wrote it, shortened.
std::string shown(const json& v) {
  std::string text = v.dump(-1, ' ', false, json::error_handler_t::replace);
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

std::string got(const json& v) {
  return "; got " + type_of(v) + " (" + shown(v) + ")";
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// The candidate a typo most likely meant, or "" when none is close: within a
// third of the length in edits (at least 2), or one contains the other
// ("lipschitz_constant" -> "lipschitz"), compared case-insensitively.
std::string closest(const std::string& key, const std::vector<std::string>& candidates) {
  const std::string k = lower(key.substr(0, 200));
  std::string best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (const auto& candidate : candidates) {
    const std::string c = lower(candidate);
    std::size_t d = edit_distance(k, c);
    bool contained = std::min(k.size(), c.size()) >= 4 &&
                     (k.find(c) != std::string::npos || c.find(k) != std::string::npos);
    bool close = d <= std::max<std::size_t>(2, k.size() / 3);
    if ((close || contained) && d < best_distance) {
      best = candidate;
      best_distance = d;
    }
  }
  return best;
}

bool is_comment(const std::string& key) {
  return key.size() >= 2 && key[0] == '/' && key[1] == '/';
}

[[noreturn]] void unknown_key(const std::string& key, const std::string& path,
                              const std::vector<std::string>& allowed, const char* section) {
  std::string message = "unknown key '" + key + "'";
  std::string suggestion = closest(key, allowed);
  // A known key of another section, with no near miss here, says where it
  // belongs (a near miss wins: "iterations" in "refinement" most likely
  // means max_iterations, not /wind/iterations).
  for (const auto& other : kSections) {
    if (!suggestion.empty()) break;
    if (other.keys == &allowed) continue;
    if (std::find(other.keys->begin(), other.keys->end(), key) == other.keys->end()) continue;
    std::string where = other.name[0] ? std::string("/") + other.name + "/" + key : "/" + key;
    throw CaseError(child(path, key), message + " in " + section + "; '" + key + "' belongs in " +
                                          (other.name[0] ? std::string("\"") + other.name + "\""
                                                         : std::string("the top level")) +
                                          " (" + where + ")");
  }
  if (!suggestion.empty()) message += "; did you mean '" + suggestion + "'?";
  message += " (allowed in " + std::string(section) + ": " + join(allowed) +
             "; keys beginning with \"//\" are comments)";
  throw CaseError(child(path, key), message);
}

void check_keys(const json& object, const std::string& path,
                const std::vector<std::string>& allowed, const char* section) {
  for (const auto& item : object.items()) {
    if (is_comment(item.key())) continue;
    if (std::find(allowed.begin(), allowed.end(), item.key()) == allowed.end())
      unknown_key(item.key(), path, allowed, section);
  }
}

const json* member(const json& object, const char* key) {
  auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

void require_object(const json& v, const std::string& path, const char* what) {
  if (!v.is_object())
    throw CaseError(path, std::string("must be an object {...} with ") + what + got(v));
}

[[noreturn]] void out_of_range(const std::string& path, const std::string& name,
                               const std::string& range, const std::string& value,
                               const std::string& meaning) {
  throw CaseError(path, name + " must be " + (range[0] == '[' || range[0] == '(' ? "in " : "") +
                            range + " (" + meaning + "); got " + value);
}

void check_real(double v, const std::string& path, const std::string& name, const RealRange& r,
                const std::string& meaning) {
  if (!r.contains(v)) out_of_range(path, name, range_text(r), number_text(v), meaning);
}

void check_int(std::int64_t v, const std::string& path, const std::string& name, const IntRange& r,
               const std::string& meaning) {
  if (!r.contains(v)) out_of_range(path, name, range_text(r), std::to_string(v), meaning);
}

double get_real(const json& v, const std::string& path, const std::string& name, const RealRange& r,
                const std::string& meaning) {
  if (!v.is_number()) {
    const std::string range = range_text(r);
    const char* in = range[0] == '[' || range[0] == '(' ? "in " : "";
    throw CaseError(path, name + " must be a number " + in + range + " (" + meaning + ")" + got(v));
  }
  double d = v.get<double>();
  check_real(d, path, name, r, meaning);
  return d;
}

// Integers may be written as 200 or 2e2, not 2.5.
std::int64_t get_int(const json& v, const std::string& path, const std::string& name,
                     const IntRange& r, const std::string& meaning) {
  auto type_error = [&]() {
    throw CaseError(
        path, name + " must be an integer in " + range_text(r) + " (" + meaning + ")" + got(v));
  };
  if (v.is_number_unsigned()) {
    auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(r.hi))
      out_of_range(path, name, range_text(r), std::to_string(u), meaning);
    return static_cast<std::int64_t>(u);
  }
  if (v.is_number_integer()) {
    auto i = v.get<std::int64_t>();
    check_int(i, path, name, r, meaning);
    return i;
  }
  if (v.is_number_float()) {
    double d = v.get<double>();
    if (!std::isfinite(d) || d != std::floor(d)) type_error();
    if (d < static_cast<double>(r.lo) || d > static_cast<double>(r.hi))
      out_of_range(path, name, range_text(r), number_text(d), meaning);
    return static_cast<std::int64_t>(d);
  }
  type_error();
  return 0;  // not reached
}

std::string get_string(const json& v, const std::string& path, const std::string& name,
                       const std::string& meaning) {
  if (!v.is_string()) throw CaseError(path, name + " must be a string (" + meaning + ")" + got(v));
  return v.get<std::string>();
}

std::size_t get_choice(const json& v, const std::string& path, const std::string& name,
                       const std::vector<std::string>& choices) {
  if (!v.is_string())
    throw CaseError(path, name + " must be one of " + quoted_list(choices) + got(v));
  const auto& s = v.get_ref<const std::string&>();
  auto it = std::find(choices.begin(), choices.end(), s);
  if (it != choices.end()) return static_cast<std::size_t>(it - choices.begin());
  std::string message = name + " must be one of " + quoted_list(choices) + "; got \"" + s + "\"";
  std::string suggestion = closest(s, choices);
  if (!suggestion.empty()) message += "; did you mean \"" + suggestion + "\"?";
  throw CaseError(path, message);
}

// ---------------------------------------------------------------------------
// Meanings, shared by type and range messages.

const char* const kMeanMergeTolerance =
    "distance in input units within which vertices of different files merge; 0 = exact";
const char* const kMeanSharpAngle = "degrees between face normals above which an edge is sharp";
const char* const kMeanArea =
    "largest triangle area after refinement, in square input units; 0 = automatic";
const char* const kMeanLipschitz = "Lipschitz constant L of the sphere radii, thesis 3.2.3 C3";
const char* const kMeanAlpha = "deep-coverage parameter alpha, thesis 3.2.3 C4";
const char* const kMeanMaxIterations = "refinement iterations";
const char* const kMeanMaxShrink = "sphere-shrinking passes per iteration";
const char* const kMeanSmoothing = "smoothing passes per iteration; 0 = no smoothing";
const char* const kMeanStagnation = "iterations without improvement before refinement stops";
const char* const kMeanMaxTriangles =
    "the largest refined surface (triangles) before refinement stops as non-converging";
const char* const kMeanMinRadius = "radius floor relative to the bounding-box diagonal";
const char* const kMeanSpacing = "interior cell size in input units; 0 = automatic";
const char* const kMeanDensity = "random interior points per unit volume; 0 = automatic";
const char* const kMeanGradedIterations = "number of shrinking distance bands";
const char* const kMeanGrowth = "size ratio between successive bands";
const char* const kMeanSeed = "seed of the random generator";
const char* const kMeanThreads = "worker threads; 0 = all cores";
const char* const kMeanSpeed = "wind speed in m/s at the reference height";
const char* const kMeanHeight = "height in m above the terrain of the reference speed";
const char* const kMeanRoughness = "aerodynamic roughness length z0 in m";
const char* const kMeanPatchRoughness = "roughness length z0 in m; 0 = the wind section's";
const char* const kMeanViscosity = "kinematic viscosity of air in m^2/s";
const char* const kMeanWindIterations = "simpleFoam iterations";
const char* const kMeanProcessors = "subdomains for mpirun -np N simpleFoam -parallel";
const char* const kMeanCollapse =
    "edges shorter than this fraction of the bounding-box diagonal collapse; 0 = none";
const char* const kMeanSnapTolerance =
    "geometric tolerance in input units (m): assembled details below it are snapped away; 0 = off";
const char* const kMeanTouchOffset =
    "outward offset (input units) of touching buildings whose union would not be a 2-manifold; "
    "0 = never";
const char* const kMeanBuildingMerge =
    "points of a broken building closer than this (input units) are merged to repair it; 0 = never";
const char* const kMeanCloseHoles = "largest planar gap (edges around it) that is closed; 0 = none";

// ---------------------------------------------------------------------------
// Values.

const std::vector<std::string> kBoundaryTypes = {"",         "patch",         "wall",
                                                 "symmetry", "symmetryPlane", "empty"};

// An OpenFOAM 'word': no whitespace, quotes, braces, parentheses, slashes or
// semicolons (they would break constant/polyMesh/boundary).
bool is_foam_word(const std::string& s) {
  for (unsigned char c : s) {
    if (c <= ' ' || c == 127 ||
        std::string("\"'/\\;{}()[]$").find(static_cast<char>(c)) != std::string::npos)
      return false;
  }
  return true;
}

void check_patch(const PatchParams& p, const std::string& path) {
  check_real(p.sharp_angle_deg, child(path, "sharp_angle_deg"), "sharp_angle_deg", kSharpAngle,
             kMeanSharpAngle);
  check_real(p.max_triangle_area, child(path, "max_triangle_area"), "max_triangle_area", kArea,
             kMeanArea);
  if (std::find(kBoundaryTypes.begin(), kBoundaryTypes.end(), p.boundary_type) ==
      kBoundaryTypes.end()) {
    std::vector<std::string> named(kBoundaryTypes.begin() + 1, kBoundaryTypes.end());
    std::string message = "boundary_type must be one of " + quoted_list(named) +
                          ", or \"\" for the default by City4CFD name; got \"" + p.boundary_type +
                          "\"";
    std::string suggestion = closest(p.boundary_type, named);
    if (!suggestion.empty()) message += "; did you mean \"" + suggestion + "\"?";
    throw CaseError(child(path, "boundary_type"), message);
  }
  if (!is_foam_word(p.boundary_name))
    throw CaseError(child(path, "boundary_name"),
                    "boundary_name must be an OpenFOAM word (no spaces, quotes, slashes, "
                    "semicolons, brackets or '$'), or \"\" to keep the input name; got \"" +
                        p.boundary_name + "\"");
}

PatchParams read_patch(const json& v, const std::string& path, const PatchParams& base,
                       const char* section) {
  check_keys(v, path, kPatchKeys, section);
  PatchParams p = base;
  if (auto* x = member(v, "sharp_angle_deg"))
    p.sharp_angle_deg = get_real(*x, child(path, "sharp_angle_deg"), "sharp_angle_deg", kSharpAngle,
                                 kMeanSharpAngle);
  if (auto* x = member(v, "max_triangle_area"))
    p.max_triangle_area =
        get_real(*x, child(path, "max_triangle_area"), "max_triangle_area", kArea, kMeanArea);
  if (auto* x = member(v, "boundary_type"))
    p.boundary_type = get_string(*x, child(path, "boundary_type"), "boundary_type",
                                 "OpenFOAM patch type: " + quoted_list(kBoundaryTypes));
  if (auto* x = member(v, "boundary_name"))
    p.boundary_name = get_string(*x, child(path, "boundary_name"), "boundary_name",
                                 "name in constant/polyMesh/boundary");
  check_patch(p, path);
  return p;
}

std::filesystem::path resolve(const std::string& s, const std::filesystem::path& case_dir) {
  std::filesystem::path p(s);
  if (p.is_relative() && !case_dir.empty()) p = case_dir / p;
  return p.lexically_normal();
}

std::filesystem::path read_input_path(const json& v, const std::string& path,
                                      const std::filesystem::path& case_dir) {
  static const char* const what =
      "input must be a file or folder path (string), or a non-empty array of them, relative to "
      "the case file's folder";
  if (!v.is_string()) throw CaseError(path, std::string(what) + got(v));
  const auto& s = v.get_ref<const std::string&>();
  if (s.empty()) throw CaseError(path, "input path is empty; " + std::string(what));
  if (s.find('\0') != std::string::npos)
    throw CaseError(path, "input path contains a NUL character");
  return resolve(s, case_dir);
}

// Duplicate keys are legal JSON but nlohmann keeps only the last; in a case
// file that is nearly always a copy-paste mistake, so find the first one
// while parsing. Array indices are tracked so the path is exact.
class DuplicateKeyFinder {
 public:
  bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        stack_.push_back({true});
        break;
      case json::parse_event_t::array_start:
        stack_.push_back({false});
        break;
      case json::parse_event_t::key: {
        Frame& top = stack_.back();
        top.key = parsed.get<std::string>();
        if (!top.keys.insert(top.key).second && !is_comment(top.key) && duplicate_.empty())
          duplicate_ = pointer();
        break;
      }
      case json::parse_event_t::value:
        element_done();
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        stack_.pop_back();
        element_done();
        break;
    }
    return true;
  }
  const std::string& duplicate() const { return duplicate_; }

 private:
  struct Frame {
    bool object;
    std::set<std::string> keys{};
    std::string key{};
    std::size_t index = 0;
  };
  void element_done() {
    if (!stack_.empty() && !stack_.back().object) ++stack_.back().index;
  }
  std::string pointer() const {
    std::string out;
    for (const auto& f : stack_)
      out += "/" + (f.object ? pointer_token(f.key) : std::to_string(f.index));
    return out;
  }
  std::vector<Frame> stack_;
  std::string duplicate_;
};

// 1-based line and column (in characters, not UTF-8 bytes) of a 1-based byte
// position as nlohmann reports it.
std::pair<std::uint64_t, std::uint64_t> line_column(std::string_view text, std::size_t byte) {
  std::size_t end = std::min(byte == 0 ? 0 : byte - 1, text.size());
  std::uint64_t line = 1, column = 1;
  for (std::size_t i = 0; i < end; ++i) {
    unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      ++line;
      column = 1;
    } else if ((c & 0xC0) != 0x80) {
      ++column;
    }
  }
  return {line, column};
}

// nlohmann's message without its "[json.exception...] parse error at line
// L, column C: " prefix (we give the position ourselves).
std::string parse_reason(const std::string& what) {
  auto pos = what.find("column ");
  if (pos != std::string::npos) {
    auto colon = what.find(": ", pos);
    if (colon != std::string::npos) return what.substr(colon + 2);
  }
  auto bracket = what.find("] ");
  return bracket == std::string::npos ? what : what.substr(bracket + 2);
}

json parse_json(std::string_view text) {
  DuplicateKeyFinder finder;
  json root;
  try {
    root = json::parse(
        text.data(), text.data() + text.size(),
        [&finder](int depth, json::parse_event_t event, json& parsed) {
          return finder(depth, event, parsed);
        },
        /*allow_exceptions=*/true, /*ignore_comments=*/true);
  } catch (const json::parse_error& e) {
    auto [line, column] = line_column(text, e.byte);
    std::string reason = parse_reason(e.what());
    // The two mistakes people make most when editing JSON by hand.
    if (reason.find("unexpected string literal; expected '}'") != std::string::npos ||
        reason.find("unexpected string literal; expected ']'") != std::string::npos)
      reason += " (is a ',' missing before it?)";
    else if (reason.find("object key - unexpected '}'") != std::string::npos ||
             reason.find("value - unexpected ']'") != std::string::npos)
      reason += " (JSON allows no ',' after the last item)";
    throw CaseError("", line, column, "", "invalid JSON: " + reason);
  } catch (const json::exception& e) {
    // e.g. out_of_range 406 "number overflow parsing '1e400'": no position.
    throw CaseError("", "invalid JSON: " + parse_reason(e.what()));
  }
  if (!finder.duplicate().empty())
    throw CaseError(finder.duplicate(),
                    "duplicate key; JSON keeps only the last value, so remove one of them");
  return root;
}

void check_wind(const WindParams& w) {
  const std::string p = "/wind";
  const Vec3& d = w.flow_direction;
  if (!is_finite(d) || (d.x == 0 && d.y == 0) || d.z != 0)
    throw CaseError(p + "/flow_direction",
                    "flow_direction must be a horizontal direction [x, y, 0] (or [x, y]) with x, y "
                    "not both 0; got [" +
                        number_text(d.x) + ", " + number_text(d.y) + ", " + number_text(d.z) + "]");
  check_real(w.reference_speed, p + "/reference_speed", "reference_speed", kReferenceSpeed,
             kMeanSpeed);
  check_real(w.reference_height, p + "/reference_height", "reference_height", kReferenceHeight,
             kMeanHeight);
  check_real(w.roughness_length, p + "/roughness_length", "roughness_length", kRoughnessLength,
             kMeanRoughness);
  // The log-law profile u ~ ln((z + z0) / z0) needs the reference height well
  // above the roughness length.
  if (!(w.roughness_length < w.reference_height))
    throw CaseError(p + "/roughness_length", "roughness_length (" +
                                                 number_text(w.roughness_length) +
                                                 ") must be smaller than reference_height (" +
                                                 number_text(w.reference_height) + ")");
  check_real(w.kinematic_viscosity, p + "/kinematic_viscosity", "kinematic_viscosity", kViscosity,
             kMeanViscosity);
  check_int(w.iterations, p + "/iterations", "iterations", kWindIterations, kMeanWindIterations);
  check_int(w.processors, p + "/processors", "processors", kProcessors, kMeanProcessors);
  for (const auto& [key, params] : w.patches) {
    const std::string path = child(p + "/patches", key);
    if (key.empty()) throw CaseError(path, "a patch name or pattern cannot be empty");
    const int role = static_cast<int>(params.role);
    if (role < 0 || role >= static_cast<int>(kWindRoles.size()))
      throw CaseError(path + "/role", "role must be one of " + quoted_list(kWindRoles));
    check_real(params.roughness_length, path + "/roughness_length", "roughness_length",
               kPatchRoughness, kMeanPatchRoughness);
  }
}

void check_assembly(const AssemblyParams& a) {
  const int mode = static_cast<int>(a.mode);
  if (mode < 0 || mode >= static_cast<int>(kAssemblyModes.size()))
    throw CaseError("/assembly/mode", "mode must be one of " + quoted_list(kAssemblyModes));
  check_real(a.collapse_edges_relative, "/assembly/collapse_edges_relative",
             "collapse_edges_relative", kCollapseRelative, kMeanCollapse);
  check_int(a.close_holes_max_edges, "/assembly/close_holes_max_edges", "close_holes_max_edges",
            kCloseHolesMaxEdges, kMeanCloseHoles);
  check_real(a.snap_tolerance, "/assembly/snap_tolerance", "snap_tolerance", kSnapTolerance,
             kMeanSnapTolerance);
  check_real(a.touch_offset, "/assembly/touch_offset", "touch_offset", kTouchOffset,
             kMeanTouchOffset);
  check_real(a.building_merge_tolerance, "/assembly/building_merge_tolerance",
             "building_merge_tolerance", kBuildingMerge, kMeanBuildingMerge);
}

AssemblyParams read_assembly(const json& x) {
  const std::string p = "/assembly";
  require_object(x, p, "the assembly parameters (mode, skip_bad_buildings, ...)");
  check_keys(x, p, kAssemblyKeys, "\"assembly\"");
  AssemblyParams a;
  if (auto* v = member(x, "mode"))
    a.mode = static_cast<AssemblyMode>(get_choice(*v, p + "/mode", "mode", kAssemblyModes));
  if (auto* v = member(x, "skip_bad_buildings")) {
    if (!v->is_boolean())
      throw CaseError(p + "/skip_bad_buildings",
                      "skip_bad_buildings must be true or false (leave out buildings that cannot "
                      "be joined)" +
                          got(*v));
    a.skip_bad_buildings = v->get<bool>();
  }
  if (auto* v = member(x, "collapse_edges_relative"))
    a.collapse_edges_relative =
        get_real(*v, p + "/collapse_edges_relative", "collapse_edges_relative", kCollapseRelative,
                 kMeanCollapse);
  if (auto* v = member(x, "close_holes_max_edges"))
    a.close_holes_max_edges =
        static_cast<int>(get_int(*v, p + "/close_holes_max_edges", "close_holes_max_edges",
                                 kCloseHolesMaxEdges, kMeanCloseHoles));
  if (auto* v = member(x, "snap_tolerance"))
    a.snap_tolerance =
        get_real(*v, p + "/snap_tolerance", "snap_tolerance", kSnapTolerance, kMeanSnapTolerance);
  if (auto* v = member(x, "touch_offset"))
    a.touch_offset =
        get_real(*v, p + "/touch_offset", "touch_offset", kTouchOffset, kMeanTouchOffset);
  if (auto* v = member(x, "building_merge_tolerance"))
    a.building_merge_tolerance =
        get_real(*v, p + "/building_merge_tolerance", "building_merge_tolerance", kBuildingMerge,
                 kMeanBuildingMerge);
  check_assembly(a);
  return a;
}

WindParams read_wind(const json& x) {
  const std::string p = "/wind";
  require_object(x, p, "the wind-case parameters");
  check_keys(x, p, kWindKeys, "\"wind\"");
  WindParams w;
  if (auto* v = member(x, "enabled")) {
    if (!v->is_boolean())
      throw CaseError(p + "/enabled",
                      "enabled must be true or false (write the simpleFoam case)" + got(*v));
    w.enabled = v->get<bool>();
  }
  if (auto* v = member(x, "flow_direction")) {
    const std::string path = p + "/flow_direction";
    if (!v->is_array() || v->size() < 2 || v->size() > 3)
      throw CaseError(path,
                      "flow_direction must be an array [x, y] or [x, y, 0] of numbers" + got(*v));
    for (std::size_t i = 0; i < v->size(); ++i) {
      if (!(*v)[i].is_number())
        throw CaseError(path + "/" + std::to_string(i),
                        "flow_direction components must be numbers" + got((*v)[i]));
      w.flow_direction[static_cast<int>(i)] = (*v)[i].get<double>();
    }
    if (v->size() == 2) w.flow_direction.z = 0;
  }
  if (auto* v = member(x, "reference_speed"))
    w.reference_speed =
        get_real(*v, p + "/reference_speed", "reference_speed", kReferenceSpeed, kMeanSpeed);
  if (auto* v = member(x, "reference_height"))
    w.reference_height =
        get_real(*v, p + "/reference_height", "reference_height", kReferenceHeight, kMeanHeight);
  if (auto* v = member(x, "roughness_length"))
    w.roughness_length =
        get_real(*v, p + "/roughness_length", "roughness_length", kRoughnessLength, kMeanRoughness);
  if (auto* v = member(x, "kinematic_viscosity"))
    w.kinematic_viscosity =
        get_real(*v, p + "/kinematic_viscosity", "kinematic_viscosity", kViscosity, kMeanViscosity);
  if (auto* v = member(x, "iterations"))
    w.iterations = static_cast<int>(
        get_int(*v, p + "/iterations", "iterations", kWindIterations, kMeanWindIterations));
  if (auto* v = member(x, "processors"))
    w.processors = static_cast<int>(
        get_int(*v, p + "/processors", "processors", kProcessors, kMeanProcessors));
  if (auto* v = member(x, "patches")) {
    const std::string pp = p + "/patches";
    require_object(*v, pp,
                   "one entry per patch name or glob pattern, e.g. {\"Terrain\": "
                   "{\"roughness_length\": 0.5}}");
    for (const auto& item : v->items()) {
      if (is_comment(item.key())) continue;
      const std::string path = child(pp, item.key());
      if (item.key().empty()) throw CaseError(path, "a patch name or pattern cannot be empty");
      require_object(item.value(), path, "the wind parameters (role, roughness_length) of a patch");
      check_keys(item.value(), path, kWindPatchKeys, "a \"wind/patches\" entry");
      WindPatchParams wp;
      if (auto* r = member(item.value(), "role"))
        wp.role = static_cast<WindRole>(get_choice(*r, path + "/role", "role", kWindRoles));
      if (auto* r = member(item.value(), "roughness_length"))
        wp.roughness_length = get_real(*r, path + "/roughness_length", "roughness_length",
                                       kPatchRoughness, kMeanPatchRoughness);
      w.patches[item.key()] = wp;
    }
  }
  check_wind(w);
  return w;
}

}  // namespace

const std::vector<std::string>& allowed_boundary_types() {
  return kBoundaryTypes;
}

CaseConfig parse_case_text(std::string_view json_text, const std::filesystem::path& case_dir) {
  const json root = parse_json(json_text);
  if (!root.is_object())
    throw CaseError("", "a case file must be a JSON object {\"input\": ..., ...}" + got(root));
  check_keys(root, "", kTopKeys, "the top level");

  CaseConfig cfg;
  cfg.case_dir = case_dir;

  const json* input = member(root, "input");
  if (!input)
    throw CaseError("/input",
                    "missing required key \"input\": the surface to mesh, a file or folder path "
                    "(or an array of them) relative to the case file's folder");
  if (input->is_array()) {
    if (input->empty())
      throw CaseError("/input", "input is an empty array; give at least one file or folder");
    for (std::size_t i = 0; i < input->size(); ++i)
      cfg.inputs.push_back(read_input_path((*input)[i], "/input/" + std::to_string(i), case_dir));
  } else {
    cfg.inputs.push_back(read_input_path(*input, "/input", case_dir));
  }

  if (auto* x = member(root, "merge_tolerance"))
    cfg.merge_tolerance =
        get_real(*x, "/merge_tolerance", "merge_tolerance", kMergeTolerance, kMeanMergeTolerance);
  if (auto* x = member(root, "stl_axes"))
    cfg.stl_axes =
        get_choice(*x, "/stl_axes", "stl_axes", kStlAxes) == 0 ? StlAxes::z_up : StlAxes::y_up;

  if (auto* x = member(root, "patch_defaults")) {
    require_object(*x, "/patch_defaults", "the parameters of every patch");
    cfg.patch_defaults =
        read_patch(*x, "/patch_defaults", cfg.patch_defaults, "\"patch_defaults\"");
  }
  if (auto* x = member(root, "patches")) {
    require_object(*x, "/patches",
                   "one entry per patch name or glob pattern, e.g. {\"Buildings*\": "
                   "{\"max_triangle_area\": 4}}");
    for (const auto& item : x->items()) {
      if (is_comment(item.key())) continue;
      const std::string path = child("/patches", item.key());
      if (item.key().empty()) throw CaseError(path, "a patch name or pattern cannot be empty");
      if (!item.value().is_object()) {
        std::string message = "must be an object with the parameters (" + join(kPatchKeys) +
                              ") of the patches named '" + item.key() + "'" + got(item.value());
        if (std::find(kPatchKeys.begin(), kPatchKeys.end(), item.key()) != kPatchKeys.end())
          message +=
              "; to set '" + item.key() + "' for every patch, use /patch_defaults/" + item.key();
        throw CaseError(path, message);
      }
      cfg.patches[item.key()] =
          read_patch(item.value(), path, cfg.patch_defaults, "a \"patches\" entry");
    }
  }

  if (auto* x = member(root, "refinement")) {
    const std::string p = "/refinement";
    require_object(*x, p, "the refinement parameters");
    check_keys(*x, p, kRefinementKeys, "\"refinement\"");
    if (auto* v = member(*x, "lipschitz"))
      cfg.lipschitz = get_real(*v, p + "/lipschitz", "lipschitz", kLipschitz, kMeanLipschitz);
    if (auto* v = member(*x, "deep_coverage_alpha"))
      cfg.deep_coverage_alpha =
          get_real(*v, p + "/deep_coverage_alpha", "deep_coverage_alpha", kAlpha, kMeanAlpha);
    auto& l = cfg.limits;
    if (auto* v = member(*x, "max_iterations"))
      l.max_iterations = static_cast<int>(
          get_int(*v, p + "/max_iterations", "max_iterations", kMaxIterations, kMeanMaxIterations));
    if (auto* v = member(*x, "max_shrink_iterations"))
      l.max_shrink_iterations =
          static_cast<int>(get_int(*v, p + "/max_shrink_iterations", "max_shrink_iterations",
                                   kMaxShrinkIterations, kMeanMaxShrink));
    if (auto* v = member(*x, "smoothing_iterations"))
      l.smoothing_iterations =
          static_cast<int>(get_int(*v, p + "/smoothing_iterations", "smoothing_iterations",
                                   kSmoothingIterations, kMeanSmoothing));
    if (auto* v = member(*x, "stagnation_iterations"))
      l.stagnation_iterations =
          static_cast<int>(get_int(*v, p + "/stagnation_iterations", "stagnation_iterations",
                                   kStagnationIterations, kMeanStagnation));
    if (auto* v = member(*x, "min_radius_relative"))
      l.min_radius_relative = get_real(*v, p + "/min_radius_relative", "min_radius_relative",
                                       kMinRadiusRelative, kMeanMinRadius);
    if (auto* v = member(*x, "max_triangles"))
      l.max_triangles = static_cast<std::size_t>(
          get_int(*v, p + "/max_triangles", "max_triangles", kMaxTriangles, kMeanMaxTriangles));
  }

  if (auto* x = member(root, "interior")) {
    const std::string p = "/interior";
    require_object(*x, p, "the interior seeding parameters");
    check_keys(*x, p, kInteriorKeys, "\"interior\"");
    auto& in = cfg.interior;
    if (auto* v = member(*x, "method"))
      in.method =
          static_cast<InteriorMethod>(get_choice(*v, p + "/method", "method", kInteriorMethods));
    if (auto* v = member(*x, "spacing"))
      in.spacing = get_real(*v, p + "/spacing", "spacing", kSpacing, kMeanSpacing);
    if (auto* v = member(*x, "density"))
      in.density = get_real(*v, p + "/density", "density", kDensity, kMeanDensity);
    if (auto* v = member(*x, "graded_iterations"))
      in.graded_iterations =
          static_cast<int>(get_int(*v, p + "/graded_iterations", "graded_iterations",
                                   kGradedIterations, kMeanGradedIterations));
    if (auto* v = member(*x, "growth"))
      in.growth = get_real(*v, p + "/growth", "growth", kGrowth, kMeanGrowth);
    if (auto* v = member(*x, "grade_to_surface_cells")) {
      if (!v->is_boolean())
        throw CaseError(p + "/grade_to_surface_cells",
                        "grade_to_surface_cells must be true or false (re-sample the interior to "
                        "match the surface cells' sizes)" +
                            got(*v));
      in.grade_to_surface_cells = v->get<bool>();
    }
  }

  if (auto* x = member(root, "random_seed")) {
    // Any unsigned 64-bit integer (written without sign or fraction).
    if (x->is_number_unsigned())
      cfg.random_seed = x->get<std::uint64_t>();
    else if (x->is_number_integer() || (x->is_number_float() && x->get<double>() < 0))
      throw CaseError("/random_seed",
                      "random_seed must be an integer in [0, " +
                          std::to_string(std::numeric_limits<std::uint64_t>::max()) + "] (" +
                          kMeanSeed + "); got " + shown(*x));
    else
      throw CaseError("/random_seed", std::string("random_seed must be a non-negative integer (") +
                                          kMeanSeed + ")" + got(*x));
  }
  if (auto* x = member(root, "threads"))
    cfg.threads = static_cast<int>(get_int(*x, "/threads", "threads", kThreads, kMeanThreads));

  if (auto* x = member(root, "wind")) cfg.wind = read_wind(*x);
  if (auto* x = member(root, "assembly")) cfg.assembly = read_assembly(*x);

  validate(cfg);
  return cfg;
}

CaseConfig load_case_file(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw CaseError(file, 0, 0, "", "is a folder; give the case file (.json) itself");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CaseError(file, 0, 0, "", "cannot open the case file (does it exist?)");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw CaseError(file, 0, 0, "", "cannot read the case file");
  const std::string text = buffer.str();

  std::filesystem::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  dir = std::filesystem::absolute(dir, ec).lexically_normal();
  if (ec) dir = path.parent_path();

  CaseConfig cfg;
  try {
    cfg = parse_case_text(text, dir);
  } catch (const CaseError& e) {
    throw CaseError(file, e.line(), e.column(), e.json_path(), e.reason());
  }
  cfg.case_file = path;
  for (std::size_t i = 0; i < cfg.inputs.size(); ++i) {
    if (!std::filesystem::exists(cfg.inputs[i], ec)) {
      std::string where = cfg.inputs.size() == 1 ? "/input" : "/input/" + std::to_string(i);
      throw CaseError(file, 0, 0, where,
                      "input '" + cfg.inputs[i].string() +
                          "' does not exist (relative paths are resolved against the case "
                          "file's folder " +
                          dir.string() + ")");
    }
  }
  return cfg;
}

CaseConfig load_case_or_input(const std::filesystem::path& path) {
  std::string extension = lower(path.extension().string());
  if (extension == ".json") return load_case_file(path);
  CaseConfig cfg;
  std::error_code ec;
  std::filesystem::path absolute = std::filesystem::absolute(path, ec);
  cfg.inputs = {(ec ? path : absolute).lexically_normal()};
  cfg.case_dir = cfg.inputs.front().parent_path();
  return cfg;
}

void validate(const CaseConfig& c) {
  if (c.inputs.empty())
    throw CaseError("/input", "no input given: name the surface file or folder to mesh");
  for (std::size_t i = 0; i < c.inputs.size(); ++i)
    if (c.inputs[i].empty())
      throw CaseError(c.inputs.size() == 1 ? "/input" : "/input/" + std::to_string(i),
                      "input path is empty");
  check_real(c.merge_tolerance, "/merge_tolerance", "merge_tolerance", kMergeTolerance,
             kMeanMergeTolerance);
  if (c.stl_axes != StlAxes::z_up && c.stl_axes != StlAxes::y_up)
    throw CaseError("/stl_axes", "stl_axes must be one of " + quoted_list(kStlAxes));
  check_patch(c.patch_defaults, "/patch_defaults");
  for (const auto& [key, params] : c.patches) {
    if (key.empty()) throw CaseError("/patches/", "a patch name or pattern cannot be empty");
    check_patch(params, child("/patches", key));
  }
  check_real(c.lipschitz, "/refinement/lipschitz", "lipschitz", kLipschitz, kMeanLipschitz);
  check_real(c.deep_coverage_alpha, "/refinement/deep_coverage_alpha", "deep_coverage_alpha",
             kAlpha, kMeanAlpha);
  check_int(c.limits.max_iterations, "/refinement/max_iterations", "max_iterations", kMaxIterations,
            kMeanMaxIterations);
  check_int(c.limits.max_shrink_iterations, "/refinement/max_shrink_iterations",
            "max_shrink_iterations", kMaxShrinkIterations, kMeanMaxShrink);
  check_int(c.limits.smoothing_iterations, "/refinement/smoothing_iterations",
            "smoothing_iterations", kSmoothingIterations, kMeanSmoothing);
  check_int(c.limits.stagnation_iterations, "/refinement/stagnation_iterations",
            "stagnation_iterations", kStagnationIterations, kMeanStagnation);
  check_real(c.limits.min_radius_relative, "/refinement/min_radius_relative", "min_radius_relative",
             kMinRadiusRelative, kMeanMinRadius);
  check_int(static_cast<long long>(c.limits.max_triangles), "/refinement/max_triangles",
            "max_triangles", kMaxTriangles, kMeanMaxTriangles);
  const int method = static_cast<int>(c.interior.method);
  if (method < 0 || method >= static_cast<int>(kInteriorMethods.size()))
    throw CaseError("/interior/method", "method must be one of " + quoted_list(kInteriorMethods));
  check_real(c.interior.spacing, "/interior/spacing", "spacing", kSpacing, kMeanSpacing);
  check_real(c.interior.density, "/interior/density", "density", kDensity, kMeanDensity);
  check_int(c.interior.graded_iterations, "/interior/graded_iterations", "graded_iterations",
            kGradedIterations, kMeanGradedIterations);
  check_real(c.interior.growth, "/interior/growth", "growth", kGrowth, kMeanGrowth);
  check_int(c.threads, "/threads", "threads", kThreads, kMeanThreads);
  check_wind(c.wind);
  check_assembly(c.assembly);
}

namespace {
json patch_json(const PatchParams& p) {
  return json{{"sharp_angle_deg", p.sharp_angle_deg},
              {"max_triangle_area", p.max_triangle_area},
              {"boundary_type", p.boundary_type},
              {"boundary_name", p.boundary_name}};
}
}  // namespace

json to_json(const CaseConfig& c) {
  json j = json::object();
  if (c.inputs.size() == 1) {
    j["input"] = c.inputs.front().generic_string();
  } else {
    json inputs = json::array();
    for (const auto& p : c.inputs) inputs.push_back(p.generic_string());
    j["input"] = inputs;
  }
  j["merge_tolerance"] = c.merge_tolerance;
  j["stl_axes"] = kStlAxes[c.stl_axes == StlAxes::y_up ? 1 : 0];
  j["patch_defaults"] = patch_json(c.patch_defaults);
  json patches = json::object();
  for (const auto& [key, params] : c.patches) patches[key] = patch_json(params);
  j["patches"] = patches;
  j["refinement"] = json{{"lipschitz", c.lipschitz},
                         {"deep_coverage_alpha", c.deep_coverage_alpha},
                         {"max_iterations", c.limits.max_iterations},
                         {"max_shrink_iterations", c.limits.max_shrink_iterations},
                         {"smoothing_iterations", c.limits.smoothing_iterations},
                         {"stagnation_iterations", c.limits.stagnation_iterations},
                         {"max_triangles", c.limits.max_triangles},
                         {"min_radius_relative", c.limits.min_radius_relative}};
  const int method = static_cast<int>(c.interior.method);
  j["interior"] = json{{"method", method >= 0 && method < 3 ? kInteriorMethods[method] : "?"},
                       {"spacing", c.interior.spacing},
                       {"density", c.interior.density},
                       {"graded_iterations", c.interior.graded_iterations},
                       {"growth", c.interior.growth},
                       {"grade_to_surface_cells", c.interior.grade_to_surface_cells}};
  j["random_seed"] = c.random_seed;
  j["threads"] = c.threads;
  const WindParams& w = c.wind;
  json wind_patches = json::object();
  for (const auto& [key, params] : w.patches) {
    const int role = static_cast<int>(params.role);
    wind_patches[key] = json{
        {"role", role >= 0 && role < static_cast<int>(kWindRoles.size()) ? kWindRoles[role] : "?"},
        {"roughness_length", params.roughness_length}};
  }
  j["wind"] = json{
      {"enabled", w.enabled},
      {"flow_direction", json::array({w.flow_direction.x, w.flow_direction.y, w.flow_direction.z})},
      {"reference_speed", w.reference_speed},
      {"reference_height", w.reference_height},
      {"roughness_length", w.roughness_length},
      {"kinematic_viscosity", w.kinematic_viscosity},
      {"iterations", w.iterations},
      {"processors", w.processors},
      {"patches", wind_patches}};
  const int mode = static_cast<int>(c.assembly.mode);
  j["assembly"] = json{
      {"mode",
       mode >= 0 && mode < static_cast<int>(kAssemblyModes.size()) ? kAssemblyModes[mode] : "?"},
      {"skip_bad_buildings", c.assembly.skip_bad_buildings},
      {"collapse_edges_relative", c.assembly.collapse_edges_relative},
      {"close_holes_max_edges", c.assembly.close_holes_max_edges},
      {"snap_tolerance", c.assembly.snap_tolerance},
      {"touch_offset", c.assembly.touch_offset},
      {"building_merge_tolerance", c.assembly.building_merge_tolerance}};
  return j;
}

void check_scale(const CaseConfig& c, const BoundingBox& bbox,
                 const std::map<std::string, double>& patch_area) {
  auto count_text = [](double n) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.3g", n);
    return std::string(buffer);
  };
  const std::string limit = count_text(kMaxEstimatedElements);

  // Surface: a refined patch has at least area / max_triangle_area triangles.
  double triangles = 0;
  std::string worst_patch;
  double worst = 0;
  for (const auto& [name, area] : patch_area) {
    const double max_area = c.params_for(name).max_triangle_area;
    if (max_area <= 0 || !(area > 0)) continue;  // 0 = automatic: the refiner sizes it
    const double n = area / max_area;
    triangles += n;
    if (n > worst) worst = n, worst_patch = name;
  }
  if (triangles > kMaxEstimatedElements) {
    // The JSON key that sets the worst patch's sizing.
    std::string path = "/patch_defaults/max_triangle_area";
    for (const auto& [key, params] : c.patches) {
      if (&params == &c.params_for(worst_patch))
        path = child("/patches", key) + "/max_triangle_area";
    }
    throw CaseError(path, "max_triangle_area asks for at least " + count_text(triangles) +
                              " surface triangles (patch '" + worst_patch + "' alone " +
                              count_text(worst) + ", area " +
                              number_text(patch_area.at(worst_patch)) + "); at most " + limit +
                              " fit in memory: raise max_triangle_area "
                              "(0 = automatic)");
  }

  if (bbox.empty()) return;
  const Vec3 e = bbox.extent();
  const double volume = e.x * e.y * e.z;
  if (!(volume > 0)) return;
  if (c.interior.spacing > 0) {
    const double sites = volume / (c.interior.spacing * c.interior.spacing * c.interior.spacing);
    if (sites > kMaxEstimatedElements)
      throw CaseError(
          "/interior/spacing",
          "spacing " + number_text(c.interior.spacing) + " would need about " + count_text(sites) +
              " interior sites in the " + number_text(e.x) + " x " + number_text(e.y) + " x " +
              number_text(e.z) + " domain; at most " + limit + " fit in memory: use spacing >= " +
              count_text(std::cbrt(volume / kMaxEstimatedElements)) + " (0 = automatic)");
  }
  if (c.interior.density > 0 && c.interior.method != InteriorMethod::lattice) {
    // Thesis 4.3.1: N = density x bounding-box volume.
    const double sites = c.interior.density * volume;
    if (sites > kMaxEstimatedElements)
      throw CaseError("/interior/density",
                      "density " + number_text(c.interior.density) + " would draw " +
                          count_text(sites) + " random points in the bounding box (volume " +
                          number_text(volume) + "); at most " + limit +
                          " fit in memory: use density <= " +
                          count_text(kMaxEstimatedElements / volume) + " (0 = automatic)");
  }
}

std::vector<std::string> unmatched_patch_keys(const CaseConfig& config,
                                              const std::vector<std::string>& patch_names) {
  std::vector<std::string> warnings;
  auto check = [&](const std::string& section, const std::string& key) {
    for (const auto& name : patch_names)
      if (is_glob_pattern(key) ? glob_match(key, name) : key == name) return;
    std::string message = child(section, key) +
                          ": matches no patch of the input (patches: " + join(patch_names) + ")";
    std::string suggestion = closest(key, patch_names);
    if (!suggestion.empty()) message += "; did you mean '" + suggestion + "'?";
    warnings.push_back(message);
  };
  for (const auto& entry : config.patches) check("/patches", entry.first);
  for (const auto& entry : config.wind.patches) check("/wind/patches", entry.first);
  return warnings;
}

ReadOptions read_options(const CaseConfig& config) {
  ReadOptions options;
  options.merge_tolerance = config.merge_tolerance;
  options.stl_axes = config.stl_axes;
  return options;
}

}  // namespace urbanvoro
