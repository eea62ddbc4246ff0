#include "csv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <istream>

namespace exmo::detail {
namespace {

constexpr std::string_view byte_order_mark{"\xEF\xBB\xBF"};

std::string_view trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

}  // namespace

std::vector<std::string> split_csv_line(std::string_view line, char separator) {
  std::vector<std::string> fields;
  std::size_t k = 0;
  while (true) {
    while (k < line.size() && (line[k] == ' ' || line[k] == '\t')) ++k;
    std::string field;
    if (k < line.size() && line[k] == '"') {
      // A quoted field: up to the closing quote, a doubled quote standing for one; what follows
      // it up to the separator is kept as it is, so that a stray character still shows in an
      // error.
      for (++k; k < line.size(); ++k) {
        if (line[k] != '"') {
          field += line[k];
        } else if (k + 1 < line.size() && line[k + 1] == '"') {
          field += '"';
          ++k;
        } else {
          ++k;
          break;
        }
      }
    }
    const std::size_t end = line.find(separator, k);
    field += trim(line.substr(k, end == std::string_view::npos ? end : end - k));
    fields.push_back(std::move(field));
    if (end == std::string_view::npos) return fields;
    k = end + 1;
  }
}

bool CsvReader::next(std::vector<std::string>& fields) {
  std::string text;
  if (!std::getline(in_, text)) return false;
  ++line_;
  std::string_view view(text);
  if (line_ == 1 && view.starts_with(byte_order_mark)) view.remove_prefix(byte_order_mark.size());
  fields.clear();
  if (trim(view).empty()) return true;
  if (separator_ == 0) {
    const bool semicolons =
        view.find(';') != std::string_view::npos && view.find(',') == std::string_view::npos;
    separator_ = semicolons ? ';' : ',';
  }
  fields = split_csv_line(view, separator_);
  return true;
}

std::optional<double> CsvReader::number(std::string_view field) const {
  return csv_number(field, separator_ == ';');
}

std::optional<double> csv_number(std::string_view field, bool decimal_comma) {
  if (!field.empty() && field.front() == '+') field.remove_prefix(1);
  std::string with_point;
  if (decimal_comma && field.find(',') != std::string_view::npos) {
    with_point = field;
    std::replace(with_point.begin(), with_point.end(), ',', '.');
    field = with_point;
  }
  double value = 0.0;
  const char* end = field.data() + field.size();
  const auto [stop, error] = std::from_chars(field.data(), end, value);
  if (field.empty() || error != std::errc() || stop != end || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

void append_csv_number(std::string& row, double value, int decimals) {
  const std::size_t start = row.size();
  fmt::format_to(std::back_inserter(row), "{:.{}f}", value, decimals);
  if (row[start] == '-' && row.find_first_not_of("0.", start + 1) == std::string::npos) {
    row.erase(start, 1);
  }
}

}  // namespace exmo::detail
