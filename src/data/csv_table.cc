#include "data/csv_table.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <utility>

#include "common/strings.h"

namespace gridrl::data {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// Narrows [begin, end) of `text` to exclude surrounding spaces, tabs and CRs.
void trim_span(const std::string& text, std::size_t* begin, std::size_t* end) {
  while (*begin < *end && is_space(text[*begin])) ++*begin;
  while (*end > *begin && is_space(text[*end - 1])) --*end;
}

bool blank(const std::string& text, std::size_t begin, std::size_t end) {
  trim_span(text, &begin, &end);
  return begin == end;
}

std::string in_quotes(std::string_view text) {
  constexpr std::size_t kMaxShown = 40;
  if (text.size() <= kMaxShown) return "'" + std::string(text) + "'";
  return "'" + std::string(text.substr(0, kMaxShown)) + "...'";
}

}  // namespace

CsvTable CsvTable::read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in)
    throw Error(SourceLocation{path, 0}, std::string("cannot open: ") + std::strerror(errno));
  const std::streamoff size = in.tellg();
  if (size < 0) throw Error(SourceLocation{path, 0}, "cannot determine file size");
  if (static_cast<std::uint64_t>(size) >= std::numeric_limits<std::uint32_t>::max()) {
    throw Error(SourceLocation{path, 0}, "file too large for the CSV reader (4 GiB or more)");
  }
  std::string text(static_cast<std::size_t>(size), '\0');
  in.seekg(0);
  if (!in.read(text.data(), size)) throw Error(SourceLocation{path, 0}, "read failed");
  return parse(path, std::move(text));
}

CsvTable CsvTable::parse(std::string path, std::string text) {
  CsvTable table;
  table.path_ = std::move(path);
  table.text_ = std::move(text);
  table.split_lines();
  return table;
}

void CsvTable::split_lines() {
  std::size_t pos = 0;
  if (text_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos = 3;  // UTF-8 byte-order mark
  reject_quotes(pos);
  int line = 0;
  while (pos < text_.size()) {
    ++line;
    const char* newline =
        static_cast<const char*>(std::memchr(text_.data() + pos, '\n', text_.size() - pos));
    const std::size_t end =
        newline ? static_cast<std::size_t>(newline - text_.data()) : text_.size();
    if (!blank(text_, pos, end)) add_row(line, pos, end);
    pos = end + 1;
  }
  if (header_.empty()) throw Error(SourceLocation{path_, 0}, "empty file: no header line");
}

// Quoted fields would be misread by the plain split, so they are refused, naming the line.
void CsvTable::reject_quotes(std::size_t from) const {
  const char* quote_char =
      static_cast<const char*>(std::memchr(text_.data() + from, '"', text_.size() - from));
  if (!quote_char) return;
  const std::size_t at = static_cast<std::size_t>(quote_char - text_.data());
  const int line = 1 + static_cast<int>(std::count(
                           text_.begin(), text_.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
  throw Error(SourceLocation{path_, line}, "quoted CSV fields are not supported");
}

// Sizes the cell index from the number of lines after the header, to avoid regrowth.
void CsvTable::reserve_cells(std::size_t header_end) {
  const std::size_t lines = static_cast<std::size_t>(
      std::count(text_.begin() + static_cast<std::ptrdiff_t>(header_end), text_.end(), '\n'));
  cell_begin_.reserve((lines + 1) * header_.size());
  cell_end_.reserve((lines + 1) * header_.size());
  row_lines_.reserve(lines + 1);
}

// Splits one line into cells; the first non-blank line becomes the header.
void CsvTable::add_row(int line, std::size_t begin, std::size_t end) {
  const bool is_header = header_.empty();
  const std::size_t first_cell = cell_begin_.size();
  std::size_t cell_start = begin;
  for (std::size_t i = begin; i <= end; ++i) {
    if (i < end && text_[i] != ',') continue;
    std::size_t b = cell_start;
    std::size_t e = i;
    trim_span(text_, &b, &e);
    cell_begin_.push_back(static_cast<std::uint32_t>(b));
    cell_end_.push_back(static_cast<std::uint32_t>(e));
    cell_start = i + 1;
  }
  const std::size_t fields = cell_begin_.size() - first_cell;
  if (is_header) {
    header_line_ = line;
    for (std::size_t k = first_cell; k < cell_begin_.size(); ++k) {
      std::string name = text_.substr(cell_begin_[k], cell_end_[k] - cell_begin_[k]);
      if (find_column(name) >= 0) {
        throw Error(SourceLocation{path_, line},
                    "duplicate column " + in_quotes(name) + " in header");
      }
      header_.push_back(std::move(name));
    }
    cell_begin_.clear();
    cell_end_.clear();
    reserve_cells(end);
    return;
  }
  if (fields != header_.size()) {
    throw Error(SourceLocation{path_, line}, "row has " + std::to_string(fields) +
                                                 " fields, the header has " +
                                                 std::to_string(header_.size()));
  }
  row_lines_.push_back(line);
}

int CsvTable::find_column(std::string_view name) const {
  for (std::size_t c = 0; c < header_.size(); ++c) {
    if (iequals(header_[c], name)) return static_cast<int>(c);
  }
  return -1;
}

std::string CsvTable::column_label(int column) const {
  return "column " + in_quotes(header_[static_cast<std::size_t>(column)]);
}

std::string_view CsvTable::cell(int row, int column) const {
  const std::size_t k =
      static_cast<std::size_t>(row) * header_.size() + static_cast<std::size_t>(column);
  return std::string_view(text_).substr(cell_begin_[k], cell_end_[k] - cell_begin_[k]);
}

bool CsvTable::number(int row, int column, double* value) const {
  const std::string_view text = cell(row, column);
  if (text.empty()) return false;
  // from_chars is locale-independent and fast, but rejects a leading '+'; allow one.
  const std::string_view digits = text.front() == '+' ? text.substr(1) : text;
  const bool signed_twice =
      text.front() == '+' && !digits.empty() && (digits.front() == '+' || digits.front() == '-');
  double parsed = 0.0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), parsed);
  if (ec != std::errc() || end != digits.data() + digits.size() || signed_twice) {
    throw Error(where(row), column_label(column) + ": " + in_quotes(text) + " is not a number");
  }
  if (!std::isfinite(parsed)) {
    throw Error(where(row),
                column_label(column) + ": " + in_quotes(text) + " is not a finite number");
  }
  *value = parsed;
  return true;
}

std::vector<std::vector<double>> CsvTable::number_columns(const std::vector<int>& columns) const {
  std::vector<std::vector<double>> values(columns.size(),
                                          std::vector<double>(static_cast<std::size_t>(rows())));
  for (int row = 0; row < rows(); ++row) {
    for (std::size_t k = 0; k < columns.size(); ++k) {
      double value = std::numeric_limits<double>::quiet_NaN();
      number(row, columns[k], &value);
      values[k][static_cast<std::size_t>(row)] = value;
    }
  }
  return values;
}

double CsvTable::required_number(int row, int column) const {
  double value = 0.0;
  if (!number(row, column, &value)) {
    throw Error(where(row),
                "column " + in_quotes(header_[static_cast<std::size_t>(column)]) + ": empty cell");
  }
  return value;
}

}  // namespace gridrl::data
