// libFuzzer target: conversion_table (fuzz/fuzz_inputs.cc says what it feeds). Run through scripts/fuzz.sh.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "fuzz/fuzz_inputs.h"

// `conversion_table_fuzz --write-seed=FILE` writes a valid table for the target's geometry
// (scripts/fuzz.sh seeds the corpus with it) and exits.
extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  for (int i = 1; i < *argc; ++i) {
    const std::string arg = (*argv)[i];
    if (arg.rfind("--write-seed=", 0) == 0) {
      lfd::fuzz::WriteConversionTableSeed(arg.substr(13));
      std::exit(0);
    }
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  lfd::fuzz::Feed("conversion_table", std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
