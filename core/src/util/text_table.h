#pragma once
// Small helpers the TRC and joint-angle files share (private to core): splitting a
// line into cells, reading numbers with the file and line in the error, formatting
// numbers, and writing a whole file through a temporary that is renamed when complete.
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "hdtrack/core/util/atomic_file.h"
#include "hdtrack/core/util/error.h"

namespace hdtrack::text {

inline void Split(std::string_view line, char separator, std::vector<std::string_view>& cells) {
  cells.clear();
  size_t start = 0;
  while (true) {
    const size_t at = line.find(separator, start);
    cells.push_back(line.substr(start, at == std::string_view::npos ? std::string_view::npos : at - start));
    if (at == std::string_view::npos) return;
    start = at + 1;
  }
}

inline std::string_view StripLineEnd(std::string_view line) {
  while (!line.empty() && (line.back() == '\r' || line.back() == '\n')) line.remove_suffix(1);
  return line;
}

// A number cell; empty cells are NaN when `empty_is_nan`, else an error.
inline double ParseNumber(const std::string& path, long line, std::string_view cell, std::string_view column,
                          bool empty_is_nan = false) {
  while (!cell.empty() && cell.front() == ' ') cell.remove_prefix(1);
  while (!cell.empty() && cell.back() == ' ') cell.remove_suffix(1);
  if (cell.empty() && empty_is_nan) return NAN;
  double value = 0;
  auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
  if (cell.empty() || ec != std::errc() || end != cell.data() + cell.size() || !std::isfinite(value))
    throw ErrorAt(path, line, "column '" + std::string(column) + "': expected a number, found '" + std::string(cell) + "'");
  return value;
}

inline void AppendFixed(std::string& out, double value, int decimals) {
  char buffer[64];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, decimals);
  if (ec != std::errc()) end = std::to_chars(buffer, buffer + sizeof buffer, value).ptr;
  std::string_view number(buffer, end - buffer);
  // One spelling of zero, so equal runs give equal bytes.
  if (number.starts_with('-') && number.find_first_not_of("-0.") == std::string_view::npos) number.remove_prefix(1);
  out.append(number);
}

inline void WriteFileReplacing(const std::string& path, std::string_view contents) { WriteFileAtomically(path, contents); }

}  // namespace hdtrack::text
