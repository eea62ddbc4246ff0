// Teach-in recordings given inline in the program, as the desk sends them: read and checked as a
// CSV recording is, with errors naming the key and the sample.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "exmo/exmo.hpp"

namespace {

const std::filesystem::path example_dir = std::filesystem::path(EXMO_SOURCE_DIR) / "examples";

//! The example's recording as inline columns: `rows` of them, from its CSV.
std::string inline_recording(std::size_t rows) {
  std::ifstream in(example_dir / "teach-in-cycle.csv");
  std::string line;
  std::getline(in, line);
  std::string columns[4];
  for (std::size_t k = 0; k < rows && std::getline(in, line); ++k) {
    std::size_t start = 0;
    for (int c = 0; c < 4; ++c) {
      const std::size_t comma = line.find(',', start);
      columns[c] += (k ? ", " : "") + line.substr(start, comma - start);
      start = comma + 1;
    }
  }
  return "{t: [" + columns[0] + "], boom: [" + columns[1] + "], arm: [" + columns[2] +
         "], bucket: [" + columns[3] + "]}";
}

std::string error_of(const std::string& text) {
  try {
    exmo::parse_program(text, example_dir, "prog");
  } catch (const exmo::ProgramError& error) {
    return error.what();
  }
  return "(no error)";
}

const std::string head = "machine: exact\nmethod: teach_in\ndecimate: 4\nclose_cycle: true\n";

TEST(TeachInInline, PlansAsTheSameRecordingFromItsCsv) {
  const exmo::Program from_csv = exmo::load_program(example_dir / "teach-in-cycle.yaml");
  const std::size_t rows = from_csv.teach_in().times.size();
  const exmo::Program inline_program =
      exmo::parse_program(head + "recording: " + inline_recording(rows) + "\n", example_dir);
  EXPECT_TRUE(inline_program.teach_in().recording.empty());
  ASSERT_EQ(inline_program.teach_in().times.size(), rows);
  EXPECT_EQ(inline_program.teach_in().positions.back(), from_csv.teach_in().positions.back());
  const exmo::Plan a = exmo::plan(from_csv), b = exmo::plan(inline_program);
  ASSERT_EQ(a.table.rows.size(), b.table.rows.size());
  for (std::size_t k = 0; k < a.table.rows.size(); k += 50) {
    EXPECT_EQ(a.table.rows[k].cylinders, b.table.rows[k].cylinders) << "row " << k;
  }
}

TEST(TeachInInline, ErrorsNameTheKeyAndTheSample) {
  EXPECT_EQ(error_of(head + "recording: {t: [0, 0.01], boom: [1.2, 1.2], arm: [1.3, 1.3]}\n"),
            "prog:5: recording.bucket: missing required key");
  EXPECT_EQ(error_of(head + "recording: {t: [0, 0.01], boom: [1.2], arm: [1.3, 1.3], bucket: "
                            "[1.0, 1.0]}\n"),
            "prog:5: recording.boom: expected a list of numbers as long as recording.t's, with at "
            "least 2 samples (t has 2)");
  EXPECT_EQ(error_of(head + "recording: {t: [0, 0.02, 0.01], boom: [1.2, 1.2, 1.2], arm: [1.3, "
                            "1.3, 1.3], bucket: [1.0, 1.0, 1.0]}\n"),
            "prog:5: recording.t[2]: 0.010000 s is not after the previous row's 0.020000 s: the "
            "rows must be sorted by time");
  EXPECT_EQ(error_of(head + "recording: {t: [0, 0.01, 0.02, 0.5], boom: [1.2, 1.2, 1.2, 1.2], "
                            "arm: [1.3, 1.3, 1.3, 1.3], bucket: [1.0, 1.0, 1.0, 1.0]}\n"),
            "prog:5: recording.t[3]: a gap of 0.480000 s after the previous row's 0.020000 s, "
            "more than 4 × the recording's median interval 0.010000 s");
  EXPECT_EQ(error_of(head + "recording: {t: [0, 0.01], boom: [1.2, 1.2], arm: [1.3, 1.3], bucket: "
                            "[1.0, 1.3]}\n"),
            "prog:5: recording.bucket[1]: 1.300000 m is outside its stroke [0.840000, 1.260000] m");
  EXPECT_EQ(error_of(head + "recording: {t: [0, 0.01], boom: [1.2, x], arm: [1.3, 1.3], bucket: "
                            "[1.0, 1.0]}\n")
                .rfind("prog:5: recording.boom[1]: ", 0),
            0u);
}

}  // namespace
