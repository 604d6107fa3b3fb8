#pragma once
// What every fuzz target checks besides "no crash": an input either reads into values that keep
// the documented guarantees, or fails with InputError / OptionError. Anything else aborts, which
// libFuzzer (and the replay) report as a finding.
#include <cstdio>
#include <cstdlib>

#define NAVSPACE_FUZZ_CHECK(condition)                                                        \
  do {                                                                                        \
    if (!(condition)) {                                                                       \
      std::fprintf(stderr, "%s:%d: fuzz check failed: %s\n", __FILE__, __LINE__, #condition); \
      std::abort();                                                                           \
    }                                                                                         \
  } while (0)
