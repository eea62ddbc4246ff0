// A program file (YAML or JSON text), read and, when it reads, planned.
#include "exmo/exmo.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = exmo::fuzz::text_of(data, size);
  exmo::fuzz::expect_only_input_errors([&] {
    // No base directory: a `machine` or `recording` path names nothing there.
    const exmo::Program program = exmo::parse_program(text, "/nonexistent", "fuzz");
    exmo::plan(program);
  });
  return 0;
}
