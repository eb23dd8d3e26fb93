// libFuzzer target for read_ply: any input must either read into a consistent mesh or throw
// ricci::IOError; anything else (another exception, a crash, a sanitizer report) is a bug.
#include <cstddef>
#include <cstdint>

#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return ricci::fuzz::check(data, size, ricci::read_ply);
}
