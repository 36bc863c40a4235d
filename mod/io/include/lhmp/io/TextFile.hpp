#pragma once
// Line-oriented reading of plain or gzip-compressed text, number parsing with file:line:field
// errors, and atomic writes.

#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace lhmp::io {

/// Reads a text file line by line; gzip files (by magic bytes) are decompressed on the fly.
///
/// A gzip file must end properly: every member (concatenated members are read one after the other)
/// must reach its end of compressed data and carry its 8-byte trailer, whose CRC-32 and length
/// must match what was decoded. A file that ends inside a member (truncated, even at a line
/// boundary), a corrupt member (a bad block, a CRC or length mismatch) or bytes after the last
/// member that are neither another member nor zero padding is a ParseError naming the file, the
/// member and the compressed byte offset; next() throws it instead of returning false.
/// The longest line LineReader returns (a longer one is a ParseError naming the file and line):
/// bounded memory for /dev/zero, a gzip bomb or a binary file given as a recording.
inline constexpr std::size_t kMaxLineBytes = std::size_t{64} << 20;

class LineReader {
 public:
  /// Throws IoError if the file cannot be opened.
  explicit LineReader(const std::string& path);
  ~LineReader();
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  /// Next line without its line terminator ("\n" or "\r\n"); false at end of file. A UTF-8
  /// byte-order mark at the start of the file is skipped.
  bool next(std::string& line);
  /// Same as next(std::string&) without a copy: the view points into the reader's buffer and stays
  /// valid until the next call.
  bool next(std::string_view& line);
  /// 1-based number of the line last returned.
  std::size_t lineNumber() const { return line_no_; }
  const std::string& path() const { return path_; }

 private:
  bool fill();
  struct Source;  // the file, decompressed if gzip
  std::string path_;
  std::unique_ptr<Source> src_;
  std::unique_ptr<char[]> buf_;  // not zero-filled: only bytes read into it are looked at
  std::size_t buf_size_ = 0;
  std::size_t pos_ = 0, end_ = 0;
  bool eof_ = false;
  bool bom_checked_ = false;
  std::size_t line_no_ = 0;
};

/// Reads a whole (plain or gzip) text file into memory, lines joined by '\n' (CRLF read as LF, a
/// final '\n' added). Throws IoError, beyond max_bytes too (/dev/zero as a config), or ParseError
/// for a truncated or corrupt gzip stream (as LineReader).
std::string readWholeFile(const std::string& path, std::size_t max_bytes = std::size_t{256} << 20);

/// A file's bytes exactly as stored (no decompression, no line handling: images, binaries).
/// Throws IoError, beyond max_bytes too.
std::string readFileBytes(const std::string& path, std::size_t max_bytes = std::size_t{256} << 20);

/// Splits on any of the delimiter characters; consecutive whitespace delimiters are merged when
/// merge_whitespace is true. Fields are trimmed of surrounding spaces.
std::vector<std::string_view> splitFields(std::string_view line, std::string_view delimiters,
                                          bool merge_whitespace = false);

/// A field as a message shows it: control bytes as \xHH, at most 80 characters (then the length).
std::string shownField(std::string_view text);

/// Parses a finite double; throws ParseError "file:line: field N (name): ..." otherwise.
double parseFiniteDouble(std::string_view text, const std::string& path, std::size_t line,
                         std::size_t field, const char* name);

/// Formats a double with the shortest text that reads back to the same value.
std::string formatDouble(double v);

/// Writes the content to path atomically: a temporary file in the same folder, flushed and renamed
/// over the destination. Throws IoError; the destination is untouched on failure.
void writeFileAtomically(const std::string& path, const std::string& content);

/// "file:line: " prefix for messages.
std::string where(const std::string& path, std::size_t line);

/// Whether two paths name one file: by identity (std::filesystem::equivalent) where both exist,
/// else by their normalised absolute paths (an output not written yet). For the commands' and the
/// Python functions' check that an output never overwrites an input.
bool sameFile(const std::string& a, const std::string& b);

}  // namespace lhmp::io
