// libFuzzer target: request_parameters (fuzz/fuzz_inputs.cc says what it feeds). Run through scripts/fuzz.sh.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "fuzz/fuzz_inputs.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  lfd::fuzz::Feed("request_parameters", std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
