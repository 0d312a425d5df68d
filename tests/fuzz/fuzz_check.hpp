// What every fuzz target shares: FUZZ_CHECK, an invariant that aborts with its text when it fails
// (libFuzzer, and the replay that ctest runs, both report an abort as a finding and keep the input),
// and the splitting of one input into the chunks a serial read or a socket would deliver.
//
// A target is one function, LLVMFuzzerTestOneInput, linked either with libFuzzer (the clang build,
// tools/fuzz.sh) or with replay_main.cpp (the normal build, which replays the corpora in ctest).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string_view>

namespace fieldtrack::fuzz {

[[noreturn]] inline void fail(const char* file, int line, const char* condition) {
  std::fprintf(stderr, "%s:%d: invariant failed: %s\n", file, line, condition);
  std::abort();
}

/// \brief The chunk sizes 1, 2, ..., period, 1, 2, ...: a pattern unlike a single push, so that a
/// parser whose result depends on where reads split the stream shows it.
template <class Push>
void push_in_chunks(std::span<const std::uint8_t> bytes, std::size_t period, Push&& push) {
  std::size_t size = 1;
  for (std::size_t at = 0; at < bytes.size();) {
    const std::size_t n = bytes.size() - at < size ? bytes.size() - at : size;
    push(bytes.subspan(at, n));
    at += n;
    size = size % period + 1;
  }
}

inline std::string_view as_text(std::span<const std::uint8_t> bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

}  // namespace fieldtrack::fuzz

#define FUZZ_CHECK(condition) \
  ((condition) ? static_cast<void>(0) : ::fieldtrack::fuzz::fail(__FILE__, __LINE__, #condition))

/// The entry point of every target: libFuzzer's, and the replay's.
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
