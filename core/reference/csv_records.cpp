#include "reference/csv_records.hpp"

#include <string>

namespace rrf::csv {
namespace {

// A blank around a cell; with tab as the separator a tab is the separator, not a blank.
bool isBlank(char c, char sep) noexcept { return (c == ' ' || c == '\t') && c != sep; }

std::string_view trim(std::string_view s) noexcept {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// The 1-based position of text[pos] in its line (which starts at line_start), counted in UTF-8
// characters as an editor counts them, not in bytes.
std::size_t characterIn(std::string_view text, std::size_t line_start, std::size_t pos) noexcept {
  std::size_t n = 1;
  for (std::size_t i = line_start; i < pos; ++i)
    if ((static_cast<unsigned char>(text[i]) & 0xC0u) != 0x80u) ++n;
  return n;
}

// Whether text[p] ends the physical line: LF, CR LF, or a CR that is the file's last byte.
bool atLineEnd(std::string_view text, std::size_t p) noexcept {
  if (p >= text.size()) return true;
  if (text[p] == '\n') return true;
  return text[p] == '\r' && (p + 1 == text.size() || text[p + 1] == '\n');
}

}  // namespace

RecordReader::RecordReader(std::string_view text) : text_(text) {
  if (text_.starts_with("\xEF\xBB\xBF")) {
    text_.remove_prefix(3);
  }
}

void RecordReader::skipIgnoredLines() {
  while (pos_ < text_.size()) {
    const std::size_t nl = text_.find('\n', pos_);
    const std::size_t end = nl == std::string_view::npos ? text_.size() : nl;
    std::string_view l = text_.substr(pos_, end - pos_);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    if (!l.empty() && l.front() != '#' && !trim(l).empty()) return;
    if (nl == std::string_view::npos) {
      pos_ = text_.size();
      return;
    }
    pos_ = nl + 1;
    ++line_;
    line_start_ = pos_;
  }
}

bool RecordReader::next(char sep, Record& out) {
  skipIgnoredLines();
  const std::size_t n = text_.size();
  if (pos_ >= n) return false;
  out.line = line_;
  out.cells.clear();
  std::size_t p = pos_;
  while (true) {
    Cell cell;
    cell.line = line_;
    while (p < n && isBlank(text_[p], sep)) ++p;
    if (p < n && text_[p] == '"') {
      cell.quoted = true;
      const std::size_t open_line = line_;
      const std::size_t open_character = characterIn(text_, line_start_, p);
      std::string content;
      ++p;
      while (true) {
        const std::size_t q = text_.find('"', p);
        const std::size_t stop = q == std::string_view::npos ? n : q;
        for (std::size_t k = p; k < stop; ++k) {
          if (text_[k] == '\n') {
            ++line_;
            line_start_ = k + 1;
          }
        }
        content.append(text_.substr(p, stop - p));
        if (q == std::string_view::npos) {
          const std::size_t last_line = text_.ends_with('\n') ? line_ - 1 : line_;
          throw SyntaxError(open_line, open_character, out.cells.size() + 1,
                            "the quote at character " + std::to_string(open_character) +
                                " opens a quoted cell that is never closed (no closing quote up to the end of the "
                                "file, line " +
                                std::to_string(last_line) + ")");
        }
        if (q + 1 < n && text_[q + 1] == '"') {  // a doubled quote is one quote of the content
          content += '"';
          p = q + 2;
          continue;
        }
        p = q + 1;
        break;
      }
      while (p < n && isBlank(text_[p], sep)) ++p;
      if (p < n && text_[p] != sep && !atLineEnd(text_, p))
        throw SyntaxError(line_, characterIn(text_, line_start_, p), out.cells.size() + 1,
                          "text after the closing quote of a quoted cell, at character " +
                              std::to_string(characterIn(text_, line_start_, p)) +
                              " (a quote inside a quoted cell is written twice: \"\")");
      cell.text = trim(content);
    } else {
      std::size_t e = p;
      while (e < n && text_[e] != sep && text_[e] != '\n') ++e;
      std::string_view v = text_.substr(p, e - p);
      if ((e == n || text_[e] == '\n') && !v.empty() && v.back() == '\r') v.remove_suffix(1);
      cell.text = trim(v);
      p = e;
    }
    out.cells.push_back(std::move(cell));
    if (p < n && text_[p] == sep) {
      ++p;
      continue;
    }
    // The end of the record: past its line end.
    if (p < n && text_[p] == '\r') ++p;
    if (p < n && text_[p] == '\n') {
      ++p;
      ++line_;
      line_start_ = p;
    }
    pos_ = p;
    return true;
  }
}

char RecordReader::detectSeparator() const {
  // A separator that leaves the record one cell does not appear in it: it cannot win over ',' (which
  // then reports the record's syntax error itself, if it has one).
  char best = ',';
  std::size_t best_cells = 1;
  Record r;
  for (const char sep : {',', ';', '\t'}) {
    RecordReader trial = *this;
    try {
      if (!trial.next(sep, r)) return ',';
    } catch (const SyntaxError&) {
      continue;
    }
    if (r.cells.size() > best_cells) {
      best = sep;
      best_cells = r.cells.size();
    }
  }
  return best;
}

}  // namespace rrf::csv
