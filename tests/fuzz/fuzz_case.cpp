// libFuzzer target for the case-file parser (issue 2, "Tests"): whatever the
// bytes, parse_case_text either returns a valid configuration or throws
// CaseError. Any other exception, a crash, a hang or a sanitizer report is a
// bug. Seeds: assets/cases/default.json and assets/samples/*/case.json.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <string_view>

#include "core/config/case_file.h"
#include "core/util/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    urbanvoro::CaseConfig config = urbanvoro::parse_case_text(text, "/case");
    // What was accepted must be valid, serialisable, and read back the same.
    urbanvoro::validate(config);
    const std::string dumped = urbanvoro::to_json(config).dump();
    urbanvoro::CaseConfig again = urbanvoro::parse_case_text(dumped, "/case");
    if (urbanvoro::to_json(again) != urbanvoro::to_json(config)) std::abort();
    for (const auto& [key, params] : config.patches) (void)config.params_for(key);
  } catch (const urbanvoro::CaseError&) {
    // The one acceptable way to reject input.
  }
  return 0;
}
