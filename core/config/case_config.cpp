#include "core/config/case_config.h"

#include <cstddef>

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
}  // namespace

const PatchParams& CaseConfig::params_for(const std::string& patch) const {
  auto it = patches.find(patch);
  if (it != patches.end()) return it->second;
  const PatchParams* best = &patch_defaults;
  std::size_t best_literals = 0;
  bool found = false;
  // std::map iterates in lexicographic order, so "strictly more literal
  // characters" keeps the first pattern among equally specific ones.
  for (const auto& [key, params] : patches) {
    if (!is_glob_pattern(key) || !glob_match(key, patch)) continue;
    std::size_t literals = literal_characters(key);
    if (!found || literals > best_literals) {
      best = &params;
      best_literals = literals;
      found = true;
    }
  }
  return *best;
}

}  // namespace urbanvoro
