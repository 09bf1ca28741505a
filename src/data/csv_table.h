// A whole CSV file held in memory with every cell located once, for fast column access.
//
// The load files are large (FeederC_P_kW.csv: 8760 rows x 164 columns) and a reader wants only
// some of their columns, so the file is read into one buffer and split into cell offsets in a
// single pass; cells are converted to numbers only when a column is asked for. Supported
// dialect: comma-separated, first non-blank line is the header, LF or CRLF line ends, an optional
// UTF-8 byte-order mark, blank lines skipped, spaces around cells ignored. Quoted fields are
// rejected with an error rather than misread (none of gridrl's inputs need them).
#ifndef GRIDRL_DATA_CSV_TABLE_H_
#define GRIDRL_DATA_CSV_TABLE_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/error.h"

namespace gridrl::data {

class CsvTable {
 public:
  // Reads and splits `path`; throws gridrl::Error (with file and line) on unreadable files,
  // an empty file, duplicate header names or rows whose field count differs from the header's.
  static CsvTable read_file(const std::string& path);
  // Same, from text already in memory; `path` is used only in messages.
  static CsvTable parse(std::string path, std::string text);

  const std::string& path() const { return path_; }
  const std::vector<std::string>& header() const { return header_; }
  int columns() const { return static_cast<int>(header_.size()); }
  int rows() const { return static_cast<int>(row_lines_.size()); }
  // Index of the header cell equal to `name` ignoring case, or -1.
  int find_column(std::string_view name) const;
  // 1-based line number of data row `row` in the file (the header is at least line 1).
  int line_of_row(int row) const { return row_lines_[static_cast<size_t>(row)]; }
  int header_line() const { return header_line_; }
  SourceLocation where(int row) const { return {path_, line_of_row(row)}; }
  // The cell's text without surrounding spaces; valid while the table lives.
  std::string_view cell(int row, int column) const;

  // Parses cell (row, column) as a finite number. Returns false for an empty cell; throws
  // gridrl::Error naming file, line and column for anything else that is not a finite number.
  bool number(int row, int column, double* value) const;
  // As number(), but an empty cell is an error too.
  double required_number(int row, int column) const;
  // The numbers of `columns`, one vector each, with NaN for an empty cell; anything else that
  // is not a finite number throws as number() does. Walks the file row by row, once: reading a
  // column at a time would stream the whole file through the cache for every column.
  std::vector<std::vector<double>> number_columns(const std::vector<int>& columns) const;

 private:
  void split_lines();
  void reject_quotes(std::size_t from) const;
  void reserve_cells(std::size_t header_end);
  void add_row(int line, std::size_t begin, std::size_t end);
  std::string column_label(int column) const;  // "column 'Bus1003'", for messages

  std::string path_;
  std::string text_;
  std::vector<std::string> header_;
  int header_line_ = 0;
  // Cell c of row r spans text_[cell_begin_[k], cell_end_[k]) with k = r * columns() + c.
  // 32-bit offsets halve the index size; read_file refuses files of 4 GiB or more.
  std::vector<std::uint32_t> cell_begin_;
  std::vector<std::uint32_t> cell_end_;
  std::vector<int> row_lines_;
};

}  // namespace gridrl::data

#endif  // GRIDRL_DATA_CSV_TABLE_H_
