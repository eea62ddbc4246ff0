// The one CSV reader and writer behind every table exmo reads or writes (recordings, lever
// scripts, setpoints.csv, tracking.csv). It reads what spreadsheets save: a UTF-8 byte-order
// mark, CRLF line ends, blanks around fields, double-quoted fields ("t", "a ""b"""), and the
// semicolon a spreadsheet of a decimal-comma locale separates fields by, its numbers then read
// with a decimal comma too. It writes fixed-point numbers in SI with one number of decimals per
// quantity, and never `-0`.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace exmo::detail {

//! Decimals per quantity, in every CSV exmo writes: times in s (1 µs), the valve commands (a
//! number in [−1, 1]), and every other quantity in SI (m, rad, their rates and accelerations,
//! m³/s).
constexpr int csv_time_decimals{6};
constexpr int csv_command_decimals{6};
constexpr int csv_si_decimals{9};

//! Reads a CSV line by line. Its fields are separated by commas, or by semicolons when its first
//! line that is not blank (the header) has a semicolon and no comma.
class CsvReader {
 public:
  explicit CsvReader(std::istream& in) : in_(in) {}
  //! The next line's fields, blanks trimmed and quotes removed; none for a blank line. False
  //! at the end of the input.
  bool next(std::vector<std::string>& fields);
  //! The line `next` read last, from 1.
  int line() const { return line_; }
  //! The field as a finite number, with a decimal comma where fields are separated by
  //! semicolons; nothing when it is not one.
  std::optional<double> number(std::string_view field) const;

 private:
  std::istream& in_;
  int line_{0};
  char separator_{0};  // found on the first line that is not blank
};

//! The fields of one CSV line, blanks trimmed and quotes removed.
std::vector<std::string> split_csv_line(std::string_view line, char separator = ',');

//! A field as a finite number (`+` allowed before it; a decimal comma if `decimal_comma`);
//! nothing when it is not one.
std::optional<double> csv_number(std::string_view field, bool decimal_comma = false);

//! Appends `value` with `decimals` decimals to `row`, fixed-point; a value that rounds to zero
//! is written `0.000…`, never `-0.000…`.
void append_csv_number(std::string& row, double value, int decimals);

}  // namespace exmo::detail
