// libFuzzer target for parse_off (issue 2): only InputError may come out.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/io/read.h"
#include "core/util/errors.h"
#include "fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    urbanvoro::fuzz::check_soup(urbanvoro::parse_off(text, "fuzz.off"));
  } catch (const urbanvoro::InputError&) {
    // The expected outcome for broken input.
  }
  return 0;
}
