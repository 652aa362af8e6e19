// Shared by the fuzz targets in this directory: a check that stops the process loudly, so that a
// broken invariant counts as a crash both under libFuzzer and in the corpus replay tests.
// Thread safety: stateless.
// Errors: a failed check prints the message to stderr and calls std::abort().
#ifndef HEADTRACK_TESTS_FUZZ_FUZZ_CHECK_H_
#define HEADTRACK_TESTS_FUZZ_FUZZ_CHECK_H_

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

// Fails the fuzz input when `cond` is false. Unlike assert(), it is never compiled out.
#define HT_FUZZ_CHECK(cond, what)                                                           \
  do {                                                                                      \
    if (!(cond)) {                                                                          \
      std::fprintf(stderr, "%s:%d: fuzz check failed: %s: %s\n", __FILE__, __LINE__, #cond, \
                   std::string(what).c_str());                                              \
      std::abort();                                                                         \
    }                                                                                       \
  } while (false)

namespace headtrack::fuzz {

inline std::string AsString(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace headtrack::fuzz

#endif  // HEADTRACK_TESTS_FUZZ_FUZZ_CHECK_H_
