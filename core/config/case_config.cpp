#include "core/config/case_config.h"

#include <cstddef>
#include <map>

namespace urbanvoro {

bool is_glob_pattern(const std::string& key) {
  return key.find_first_of("*?") != std::string::npos;
}

bool glob_match(const std::string& pattern, const std::string& name) {
  // Greedy match with backtracking to the last '*' only: O(|pattern|·|name|)
  // worst case, never exponential (a case file is user input).
  std::size_t p = 0, n = 0;
  std::size_t star = std::string::npos, star_n = 0;
  while (n < name.size()) {
    if (p < pattern.size() && (pattern[p] == '?' || pattern[p] == name[n])) {
      ++p;
      ++n;
    } else if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      star_n = n;
    } else if (star != std::string::npos) {
      p = star + 1;
      n = ++star_n;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

namespace {
std::size_t literal_characters(const std::string& pattern) {
  std::size_t count = 0;
  for (char c : pattern)
    if (c != '*' && c != '?') ++count;
  return count;
}

// An exact name wins; else the matching pattern with the most literal
// characters (std::map iterates in lexicographic order, so "strictly more"
// keeps the first among equally specific patterns); else null.
template <class Params>
const Params* best_entry(const std::map<std::string, Params>& entries, const std::string& name) {
  auto it = entries.find(name);
  if (it != entries.end()) return &it->second;
  const Params* best = nullptr;
  std::size_t best_literals = 0;
  for (const auto& [key, params] : entries) {
    if (!is_glob_pattern(key) || !glob_match(key, name)) continue;
    std::size_t literals = literal_characters(key);
    if (!best || literals > best_literals) {
      best = &params;
      best_literals = literals;
    }
  }
  return best;
}

}  // namespace

const PatchParams& CaseConfig::params_for(const std::string& patch) const {
  const PatchParams* p = best_entry(patches, patch);
  return p ? *p : patch_defaults;
}

const WindPatchParams& WindParams::params_for(const std::string& patch) const {
  static const WindPatchParams automatic{};
  const WindPatchParams* p = best_entry(patches, patch);
  return p ? *p : automatic;
}

double WindParams::roughness_for(const std::string& patch) const {
  double z0 = params_for(patch).roughness_length;
  return z0 > 0 ? z0 : roughness_length;
}

}  // namespace urbanvoro
