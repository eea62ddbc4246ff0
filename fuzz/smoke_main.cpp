// A fuzz target run without libFuzzer, in the normal build (`make test`): every file of its
// regression corpus (fuzz/corpus/TARGET/, the seeds and every input that once failed), then a
// fixed-seed run of mutations of them. A finding aborts, as under libFuzzer.
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

void run(const std::string& input) {
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
}

//! Fragments that break parsers more often than random bytes do.
constexpr std::array<const char*, 14> tokens{"[",  "{",   "}",    "]",  ":",  ",",   "1e999",
                                             "-0", "nan", "\xff", "\n", "\"", "<a>", "1e-9"};

//! One random edit of `input`: a byte changed, a token inserted, a span cut or repeated, or a
//! splice with another input.
std::string mutate(std::string input, const std::vector<std::string>& inputs,
                   std::mt19937& random) {
  const auto below = [&](std::size_t n) {
    return n == 0 ? std::size_t{0} : std::uniform_int_distribution<std::size_t>(0, n - 1)(random);
  };
  const std::size_t at = below(input.size() + 1);
  switch (below(5)) {
    case 0:
      if (!input.empty()) input[below(input.size())] = static_cast<char>(below(256));
      break;
    case 1:
      input.insert(at, tokens[below(tokens.size())]);
      break;
    case 2:
      input.erase(at, below(16) + 1);
      break;
    case 3:
      input.insert(at, input.substr(at, below(64) + 1));
      break;
    default: {
      const std::string& other = inputs[below(inputs.size())];
      input = input.substr(0, at) + other.substr(std::min(other.size(), below(other.size() + 1)));
    }
  }
  return input;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIRECTORY [MUTATIONS]\n", argv[0]);
    return 2;
  }
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(argv[1])) {
    if (entry.is_regular_file()) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());  // the same order, so the same mutations, every run
  std::vector<std::string> inputs;
  for (const auto& file : files) {
    std::ifstream in(file, std::ios::binary);
    inputs.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    run(inputs.back());
  }
  if (inputs.empty()) {
    std::fprintf(stderr, "%s: no corpus\n", argv[1]);
    return 2;
  }
  const int mutations = argc > 2 ? std::atoi(argv[2]) : 1000;
  std::mt19937 random(19);
  for (int k = 0; k < mutations; ++k) {
    std::string input = inputs[k % inputs.size()];
    const int edits = 1 + static_cast<int>(random() % 4);
    for (int e = 0; e < edits; ++e) input = mutate(std::move(input), inputs, random);
    run(input);
  }
  std::printf("%zu corpus inputs and %d mutations: no finding\n", inputs.size(), mutations);
  return 0;
}
