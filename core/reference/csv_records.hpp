#pragma once
// The records of a delimited text file as spreadsheets and motion-capture tools write it (RFC 4180): a
// cell may be quoted, and a quoted cell may hold the separator, line breaks (LF or CR LF) and doubled
// quotes. On top of RFC 4180, as profile files need (docs/profiles.md): lines starting with '#' and
// blank lines between records are skipped, a UTF-8 byte-order mark is dropped, blanks around a cell
// (inside or outside its quotes) are removed, and a quote in the middle of an unquoted cell is an
// ordinary character. Line numbers count physical lines, so a record after a cell with a line break
// still has the line number an editor shows.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace rrf::csv {

struct Cell {
  std::string text;      // unquoted, doubled quotes undone, surrounding blanks removed
  std::size_t line = 0;  // 1-based physical line where the cell starts
  bool quoted = false;
};

struct Record {
  std::size_t line = 0;  // 1-based physical line where the record starts
  std::vector<Cell> cells;
};

// A record that cannot be split: where (physical line, 1-based character in that line, 1-based cell of
// the record) and what is wrong.
class SyntaxError : public std::runtime_error {
 public:
  SyntaxError(std::size_t line, std::size_t character, std::size_t cell, std::string detail)
      : std::runtime_error(detail), line_(line), character_(character), cell_(cell), detail_(std::move(detail)) {}
  std::size_t line() const noexcept { return line_; }
  std::size_t character() const noexcept { return character_; }
  std::size_t cell() const noexcept { return cell_; }
  const std::string& detail() const noexcept { return detail_; }

 private:
  std::size_t line_;
  std::size_t character_;
  std::size_t cell_;
  std::string detail_;
};

// Reads records one after the other from text that outlives the reader. Copyable, so a caller can try
// the next record with several separators.
class RecordReader {
 public:
  explicit RecordReader(std::string_view text);

  // The next record split at sep (',', ';' or tab), skipping comment and blank lines; false at the end.
  // Throws SyntaxError for a quote that is never closed or text after a closing quote.
  bool next(char sep, Record& out);

  // Which of ',', ';', tab splits the next record into the most cells, quotes respected: ',' on a tie,
  // when none splits it, or when the others cannot split it for a syntax error. Consumes nothing.
  char detectSeparator() const;

 private:
  void skipIgnoredLines();

  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;        // of pos_
  std::size_t line_start_ = 0;  // offset of the start of line_
};

}  // namespace rrf::csv
