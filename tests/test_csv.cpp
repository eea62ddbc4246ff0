// The CSV files as spreadsheets save them and as exmo writes them (issue 17): a recording or a
// lever script saved by Excel (a byte-order mark, a quoted header, CRLF, blanks) reads as the
// plain file does, and every table exmo writes has one number of decimals per column, in
// fixed-point, with no `-0`.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "exmo/exmo.hpp"

namespace {

const std::filesystem::path examples = std::filesystem::path(EXMO_SOURCE_DIR) / "examples";

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

//! `csv` as Excel saves it: a byte-order mark, every field quoted in the header, a blank after
//! each comma of the rows, some numbers quoted, CRLF line ends and a trailing blank line.
std::string as_excel_saves(const std::string& csv) {
  std::istringstream in(csv);
  std::string line, out = "\xEF\xBB\xBF";
  for (int row = 0; std::getline(in, line); ++row) {
    if (row == 0) {
      out.append(1, '"')
          .append(std::regex_replace(line, std::regex(","), "\",\""))
          .append("\"\r\n");
      continue;
    }
    const std::string spaced = std::regex_replace(line, std::regex(","), ", ");
    const std::size_t comma = spaced.find(',');
    if (row % 2 == 0) {
      out.append(1, '"').append(spaced, 0, comma).append(1, '"').append(spaced, comma);
    } else {
      out.append(spaced);
    }
    out.append("\r\n");
  }
  return out.append("\r\n");
}

exmo::Recording read_recording(const std::string& text, const exmo::Kinematics& kinematics) {
  std::istringstream in(text);
  return exmo::read_recording_csv(in, "taught.csv", exmo::Space::Cylinders, kinematics);
}

//! The message reading `text` as a recording on `exact` fails with; "(no error)" if it reads.
std::string error_of(const std::string& text) {
  try {
    read_recording(text, exmo::Kinematics(exmo::load_machine("exact")));
  } catch (const exmo::Error& error) {
    return error.what();
  }
  return "(no error)";
}

TEST(Csv, ARecordingSavedByExcelReadsAsThePlainFile) {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  const std::string plain = read_text(examples / "teach-in-cycle.csv");
  const std::string excel = as_excel_saves(plain);
  ASSERT_TRUE(excel.starts_with("\xEF\xBB\xBF\"t\",\"boom\",\"arm\",\"bucket\"\r\n"));
  const exmo::Recording expected = read_recording(plain, kinematics);
  const exmo::Recording read = read_recording(excel, kinematics);
  ASSERT_EQ(read.times.size(), expected.times.size());
  for (std::size_t k = 0; k < read.times.size(); ++k) {
    EXPECT_EQ(read.times[k], expected.times[k]) << k;
    EXPECT_EQ(read.positions[k], expected.positions[k]) << k;
  }
}

TEST(Csv, QuotesDoNotHideABadValue) {
  EXPECT_EQ(error_of("\"t\",\"boom\",\"arm\"\r\n0,1.2,1.2\r\n"),
            "taught.csv:1: bucket: missing column (the header must name t, boom, arm and bucket; "
            "it names t, boom, arm)");
  EXPECT_EQ(error_of("t,boom,arm,bucket\r\n0,1.2,1.2,1.0\r\n0.01,\"1.2x\",1.2,1.0\r\n"),
            "taught.csv:3: boom: '1.2x' is not a finite number");
  // A comma inside quotes is part of the field, not a separator.
  EXPECT_EQ(error_of("t,boom,arm,bucket\n0,\"1,2\",1.2,1.0\n"),
            "taught.csv:2: boom: '1,2' is not a finite number");
}

//! `csv` as a spreadsheet of a decimal-comma locale saves it: semicolons between the fields and
//! a decimal comma in every number.
std::string with_semicolons(const std::string& csv) {
  std::string out;
  for (const char c : csv) out += c == ',' ? ';' : c == '.' ? ',' : c;
  return out;
}

//! The recording's positions in mm, its header giving its units as spreadsheets write them.
std::string in_mm(const std::string& csv) {
  std::istringstream in(csv);
  std::string line, out;
  std::getline(in, line);
  out = "t [s],boom (mm),arm [mm],bucket [mm]\n";
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string t, value;
    std::getline(row, t, ',');
    out += t;
    while (std::getline(row, value, ',')) out += fmt::format(",{:.3f}", std::stod(value) * 1e3);
    out += '\n';
  }
  return out;
}

void expect_same_recording(const exmo::Recording& read, const exmo::Recording& expected,
                           double tolerance) {
  ASSERT_EQ(read.times.size(), expected.times.size());
  for (std::size_t k = 0; k < read.times.size(); ++k) {
    EXPECT_EQ(read.times[k], expected.times[k]) << k;
    EXPECT_LE((read.positions[k] - expected.positions[k]).cwiseAbs().maxCoeff(), tolerance) << k;
  }
}

TEST(Csv, ARecordingWithSemicolonsAndDecimalCommasReadsAsThePlainFile) {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  const std::string plain = read_text(examples / "teach-in-cycle.csv");
  const std::string semicolons = with_semicolons(plain);
  ASSERT_TRUE(semicolons.starts_with("t;boom;arm;bucket\n0,00;1,202496;"));
  expect_same_recording(read_recording(semicolons, kinematics), read_recording(plain, kinematics),
                        0.0);
}

TEST(Csv, AHeaderGivesItsColumnsUnits) {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  const std::string plain = read_text(examples / "teach-in-cycle.csv");
  const std::string mm = in_mm(plain);
  ASSERT_TRUE(mm.starts_with("t [s],boom (mm),arm [mm],bucket [mm]\n0.00,1202.496,"));
  expect_same_recording(read_recording(mm, kinematics), read_recording(plain, kinematics), 1e-12);
  // With a semicolon, the units and the decimal comma together.
  expect_same_recording(read_recording(with_semicolons(mm), kinematics),
                        read_recording(plain, kinematics), 1e-12);
}

TEST(Csv, ARecordingInMmWithoutUnitsGetsAHint) {
  EXPECT_EQ(error_of("t,boom,arm,bucket\n0,1202.496,1286.704,1001.872\n"),
            "taught.csv:2: boom: 1202.496000 m is outside its stroke [0.905000, 1.305000] m; did "
            "you mean 1202.5 mm? A column whose header gives no unit is in m: name it `boom [mm]`");
  // A reading far out in any unit gets no hint.
  EXPECT_EQ(error_of("t,boom,arm,bucket\n0,7,1.2,1.0\n"),
            "taught.csv:2: boom: 7.000000 m is outside its stroke [0.905000, 1.305000] m");
  // A unit the column's quantity has not is refused by its header.
  EXPECT_EQ(error_of("t,boom [furlong],arm,bucket\n0,1.2,1.2,1.0\n"),
            "taught.csv:1: boom: header `boom [furlong]`: unknown unit 'furlong' in '1 furlong': "
            "expected a length (a number in SI, or a string with a unit: mm, cm, m, in, ft)");
}

TEST(Csv, ALeverScriptSavedByExcelReadsAsThePlainFile) {
  const std::string plain = "t,boom,arm,bucket\n0,0,0,0\n1.5,0.5,-0.25,1\n3,0,0,-1\n";
  const auto dir =
      std::filesystem::temp_directory_path() /
      ("exmo-csv-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "plain.csv", std::ios::binary) << plain;
  std::ofstream(dir / "excel.csv", std::ios::binary) << as_excel_saves(plain);
  const exmo::LeverScript expected = exmo::load_lever_script(dir / "plain.csv");
  const exmo::LeverScript read = exmo::load_lever_script(dir / "excel.csv");
  ASSERT_EQ(expected.times.size(), 3u);
  EXPECT_EQ(read.times, expected.times);
  EXPECT_EQ(read.levers, expected.levers);
  std::filesystem::remove_all(dir);
}

//! The rows of a CSV text, split at the commas (exmo writes no quotes).
std::vector<std::vector<std::string>> rows_of(const std::string& csv) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(csv);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) fields.push_back(cell);
    rows.push_back(fields);
  }
  return rows;
}

std::size_t decimals(const std::string& field) {
  const auto point = field.find('.');
  return point == std::string::npos ? 0 : field.size() - point - 1;
}

//! Every value is fixed-point (no exponent), none is `-0.000…`, and each column has one number
//! of decimals in every row.
void expect_one_precision_per_column(const std::string& csv, const std::string& name) {
  const auto rows = rows_of(csv);
  ASSERT_GT(rows.size(), 10u) << name;
  const std::vector<std::string>& header = rows.front();
  const std::regex fixed(R"(-?[0-9]+(\.[0-9]+)?)"), negative_zero(R"(-0(\.0*)?)");
  for (std::size_t k = 1; k < rows.size(); ++k) {
    ASSERT_EQ(rows[k].size(), header.size()) << name << " row " << k;
    for (std::size_t c = 0; c < header.size(); ++c) {
      const std::string& field = rows[k][c];
      EXPECT_TRUE(std::regex_match(field, fixed)) << name << " " << header[c] << ": " << field;
      EXPECT_FALSE(std::regex_match(field, negative_zero))
          << name << " " << header[c] << " row " << k;
      EXPECT_EQ(decimals(field), decimals(rows[1][c])) << name << " " << header[c] << " row " << k;
    }
  }
}

TEST(Csv, TheTablesExmoWritesHaveOnePrecisionPerColumnAndNoNegativeZero) {
  // Fig. 4's program: cylinders at rest at both ends, so rates and accelerations that round to
  // zero, which were written `-0.000000000`.
  const exmo::ProgramFile file = exmo::load_program_file(examples / "ptp2-fig4.yaml");
  const exmo::Plan plan = exmo::plan(file.program);
  std::ostringstream setpoints;
  exmo::write_csv(plan.table, setpoints);
  expect_one_precision_per_column(setpoints.str(), "setpoints.csv");
  // pump_flow in m³/s with the decimals of every other SI column (it was in 1e-3 notation).
  const auto rows = rows_of(setpoints.str());
  EXPECT_EQ(rows.front().back(), "pump_flow");
  EXPECT_EQ(decimals(rows[1].back()), decimals(rows[1][1]));

  const exmo::SimulationResult result = exmo::simulate_program(file.program, plan, file.simulation);
  std::ostringstream tracking;
  exmo::write_tracking_csv(result, tracking);
  expect_one_precision_per_column(tracking.str(), "tracking.csv");
  // The cylinder lengths have the decimals of setpoints.csv's: one precision per quantity.
  EXPECT_EQ(decimals(rows_of(tracking.str())[1][1]), decimals(rows[1][1]));
}

TEST(Csv, ARecordingWrittenReadsBackAsItWas) {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  const exmo::Recording recording =
      read_recording(read_text(examples / "teach-in-cycle.csv"), kinematics);
  std::ostringstream out;
  exmo::write_recording_csv(recording, out);
  expect_one_precision_per_column(out.str(), "recording");
  const exmo::Recording read = read_recording(out.str(), kinematics);
  ASSERT_EQ(read.times.size(), recording.times.size());
  for (std::size_t k = 0; k < read.times.size(); ++k) {
    EXPECT_NEAR(read.times[k], recording.times[k], 1e-9);
    EXPECT_LT((read.positions[k] - recording.positions[k]).norm(), 1e-9);
  }
}

}  // namespace
