#include "lhmp/io/TextFile.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <system_error>

#include "lhmp/mod/AtomicFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"

namespace lhmp::io {

std::string where(const std::string& path, std::size_t line) {
  return path + ":" + std::to_string(line) + ": ";
}

// The bytes of a file: copied as they are, or decoded member by member with zlib's inflate if the
// file begins with the gzip magic (1f 8b). Unlike gzread, which takes a file that ends inside a
// member for the end of the data, every member must reach Z_STREAM_END (inflate has then checked
// its trailer: CRC-32 and length); the end of the file is accepted only between members.
struct LineReader::Source {
  std::string path;
  int fd = -1;
  bool gzip = false;
  z_stream zs{};
  bool z_ready = false;
  // Input bytes; not zero-filled: only what read(2) wrote is ever looked at.
  static constexpr std::size_t kInBytes = std::size_t{1} << 18;
  std::unique_ptr<unsigned char[]> in{new unsigned char[kInBytes]};
  std::size_t plain_pos = 0, plain_end = 0;  // plain files: the bytes read by the magic check
  std::uint64_t file_bytes = 0;              // bytes read from the file so far
  bool file_eof = false;
  bool in_member = false;  // inside a gzip member (its end not yet reached)
  bool padding = false;    // zero bytes after the last member (gzip ignores them; so do we)
  std::uint64_t members = 0;
  bool done = false;

  explicit Source(const std::string& p) : path(p) {
    fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw IoError(p + ": cannot open (" + std::strerror(errno) + ")");
    // The magic check: up to two bytes (a short read is retried until the end of the file).
    try {
      while (plain_end < 2) {
        const std::size_t got = readMore(in.get() + plain_end, kInBytes - plain_end, 0);
        if (got == 0) break;
        plain_end += got;
      }
    } catch (...) {
      ::close(fd);
      throw;
    }
    gzip = plain_end >= 2 && in[0] == 0x1f && in[1] == 0x8b;
    if (gzip) {
      if (inflateInit2(&zs, 15 + 16) != Z_OK) {
        ::close(fd);
        throw IoError(p + ": cannot start the gzip decoder (out of memory)");
      }
      z_ready = true;
      zs.next_in = in.get();
      zs.avail_in = static_cast<uInt>(plain_end);
    }
  }
  ~Source() {
    if (z_ready) inflateEnd(&zs);
    if (fd >= 0) ::close(fd);
  }
  Source(const Source&) = delete;
  Source& operator=(const Source&) = delete;

  // One read(2) into [dst, dst + n); 0 at the end of the file. line: for the message.
  std::size_t readMore(unsigned char* dst, std::size_t n, std::size_t line) {
    if (file_eof || n == 0) return 0;
    for (;;) {
      const ssize_t r = ::read(fd, dst, n);
      if (r < 0 && errno == EINTR) continue;
      if (r < 0)
        throw IoError(path + ": read error after line " + std::to_string(line) + " (" +
                      std::strerror(errno) + ")");
      if (r == 0) file_eof = true;
      file_bytes += static_cast<std::uint64_t>(r);
      return static_cast<std::size_t>(r);
    }
  }

  // Moves the unread input to the front of the buffer and reads more behind it; false if nothing
  // is left to read.
  bool refill(std::size_t line) {
    const std::size_t keep = zs.avail_in;
    if (keep > 0 && zs.next_in != in.get()) std::memmove(in.get(), zs.next_in, keep);
    const std::size_t got = readMore(in.get() + keep, kInBytes - keep, line);
    zs.next_in = in.get();
    zs.avail_in = static_cast<uInt>(keep + got);
    return got > 0;
  }

  // Offset in the file of the next compressed byte inflate would read.
  std::uint64_t offset() const { return file_bytes - zs.avail_in; }

  std::string memberText() const { return "gzip member " + std::to_string(members + 1); }

  // A truncated or corrupt stream: the message up to and after the line count, which is filled in
  // when the error is thrown (the bytes decoded before it are returned first).
  struct Failed {};
  bool failed = false;
  std::string fail_head, fail_tail;
  [[noreturn]] void fail(std::string head, std::string tail) {
    fail_head = std::move(head);
    fail_tail = std::move(tail);
    throw Failed{};
  }
  [[noreturn]] void corrupt(const std::string& what) {
    fail(path + ": corrupt gzip stream: " + what + " (" + memberText() + ", compressed byte " +
             std::to_string(offset()) + " of " + std::to_string(file_bytes) +
             "; decoded up to line ",
         ")");
  }
  [[noreturn]] void throwFailure(std::size_t line) const {
    throw ParseError(fail_head + std::to_string(line) + fail_tail);
  }

  // Up to n decoded bytes; 0 only at the proper end of the data. Throws IoError, or ParseError for
  // a truncated or corrupt stream once the bytes decoded before the damage have been returned.
  std::size_t read(char* out, std::size_t n, std::size_t line) {
    if (failed) throwFailure(line);
    if (done || n == 0) return 0;
    if (!gzip) {
      if (plain_pos < plain_end) {
        const std::size_t k = std::min(n, plain_end - plain_pos);
        std::memcpy(out, in.get() + plain_pos, k);
        plain_pos += k;
        return k;
      }
      const std::size_t k = readMore(reinterpret_cast<unsigned char*>(out), n, line);
      if (k == 0) done = true;
      return k;
    }
    zs.next_out = reinterpret_cast<Bytef*>(out);
    zs.avail_out = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    const uInt want = zs.avail_out;
    try {
      decode(line);
    } catch (const Failed&) {
      failed = true;
    }
    const std::size_t got = want - zs.avail_out;
    if (failed && got == 0) throwFailure(line);
    return got;
  }

  // Fills zs's output buffer, or up to the end of the data.
  void decode(std::size_t line) {
    while (zs.avail_out > 0) {
      if (zs.avail_in == 0 && !refill(line)) {
        if (in_member)
          fail(path + ": truncated gzip stream: the file ends inside " + memberText() + " after " +
                   std::to_string(file_bytes) +
                   " bytes, before the end of its compressed data and its 8-byte trailer "
                   "(CRC-32 and length); decoded up to line ",
               " (copy or compress the file again)");
        done = true;
        return;
      }
      if (!in_member) {
        // Between members: another member (its magic), zero padding, or nothing else.
        if (!padding && zs.next_in[0] == 0x1f) {
          if (zs.avail_in < 2 && !refill(line)) corrupt("1 byte after the last member");
          if (zs.next_in[1] == 0x8b) {
            if (inflateReset(&zs) != Z_OK) corrupt("cannot restart the decoder");
            in_member = true;
          }
        }
        if (!in_member) {
          if (zs.next_in[0] != 0)
            corrupt("bytes after the end of the last member that are not another gzip member");
          padding = true;
          while (zs.avail_in > 0 && zs.next_in[0] == 0) {
            ++zs.next_in;
            --zs.avail_in;
          }
          continue;
        }
      }
      const int ret = inflate(&zs, Z_NO_FLUSH);
      if (ret == Z_STREAM_END) {
        // inflate has checked the member's trailer (CRC-32 and length of the decoded data).
        in_member = false;
        ++members;
        continue;
      }
      if (ret == Z_OK) continue;
      if (ret == Z_BUF_ERROR && zs.avail_in == 0) continue;  // needs more input
      if (ret == Z_MEM_ERROR) throw IoError(path + ": out of memory decoding the gzip stream");
      corrupt(zs.msg ? zs.msg : ("zlib error " + std::to_string(ret)));
    }
  }
};

LineReader::LineReader(const std::string& path)
    : path_(path), buf_(new char[std::size_t{1} << 20]), buf_size_(std::size_t{1} << 20) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw IoError(path + ": is a directory, not a file");
  src_ = std::make_unique<Source>(path);
}

LineReader::~LineReader() = default;

bool LineReader::fill() {
  if (eof_) return false;
  if (pos_ > 0) {
    std::memmove(buf_.get(), buf_.get() + pos_, end_ - pos_);
    end_ -= pos_;
    pos_ = 0;
  }
  if (end_ == buf_size_) {           // a line longer than the buffer
    if (buf_size_ >= kMaxLineBytes)  // /dev/zero, a gzip bomb, a binary file: bounded memory
      throw ParseError(where(path_, line_no_ + 1) + "a line longer than " +
                       std::to_string(kMaxLineBytes >> 20) +
                       " MiB (not a text file, or one without line breaks)");
    std::unique_ptr<char[]> bigger(new char[2 * buf_size_]);
    std::memcpy(bigger.get(), buf_.get(), end_);
    buf_ = std::move(bigger);
    buf_size_ *= 2;
  }
  const std::size_t n = src_->read(buf_.get() + end_, buf_size_ - end_, line_no_);
  if (n == 0) {
    eof_ = true;
    return false;
  }
  end_ += n;
  return true;
}

bool LineReader::next(std::string& line) {
  std::string_view v;
  if (!next(v)) return false;
  line.assign(v.data(), v.size());
  return true;
}

bool LineReader::next(std::string_view& line) {
  if (line_no_ == 0 && !bom_checked_) {  // a UTF-8 byte-order mark is not part of the first line
    bom_checked_ = true;
    while (end_ - pos_ < 3 && fill()) {
    }
    if (end_ - pos_ >= 3 && std::memcmp(buf_.get() + pos_, "\xEF\xBB\xBF", 3) == 0) pos_ += 3;
  }
  for (;;) {
    const char* begin = buf_.get() + pos_;
    const void* nl = std::memchr(begin, '\n', end_ - pos_);
    if (nl) {
      const char* stop = static_cast<const char*>(nl);
      std::size_t len = stop - begin;
      if (len > 0 && begin[len - 1] == '\r') --len;
      line = std::string_view(begin, len);
      pos_ += (stop - begin) + 1;
      ++line_no_;
      return true;
    }
    if (!fill()) {
      if (pos_ == end_) return false;
      std::size_t len = end_ - pos_;
      const char* b = buf_.get() + pos_;
      if (len > 0 && b[len - 1] == '\r') --len;
      line = std::string_view(b, len);
      pos_ = end_;
      ++line_no_;
      return true;
    }
  }
}

std::string readWholeFile(const std::string& path, std::size_t max_bytes) {
  LineReader r(path);
  std::string out;
  std::string_view line;
  while (r.next(line)) {
    if (out.size() + line.size() + 1 > max_bytes)
      throw IoError(path + ": larger than " + std::to_string(max_bytes >> 20) +
                    " MiB, more than lhmp reads whole (a config, map or summary file expected)");
    out += line;
    out += '\n';
  }
  return out;
}

std::string readFileBytes(const std::string& path, std::size_t max_bytes) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw IoError(path + ": is a directory, not a file");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw IoError(path + ": cannot open (" + std::strerror(errno) + ")");
  std::string out;
  char chunk[1 << 16];
  for (;;) {
    const std::size_t n = std::fread(chunk, 1, sizeof chunk, f);
    if (n == 0) break;
    if (out.size() + n > max_bytes) {
      std::fclose(f);
      throw IoError(path + ": larger than " + std::to_string(max_bytes >> 20) + " MiB");
    }
    out.append(chunk, n);
  }
  const bool bad = std::ferror(f) != 0;
  std::fclose(f);
  if (bad) throw IoError(path + ": read failed");
  return out;
}

std::vector<std::string_view> splitFields(std::string_view line, std::string_view delimiters,
                                          bool merge_whitespace) {
  std::vector<std::string_view> out;
  auto trim = [](std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
    return s;
  };
  if (merge_whitespace) {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && delimiters.find(line[i]) != std::string_view::npos) ++i;
      if (i >= line.size()) break;
      std::size_t j = i;
      while (j < line.size() && delimiters.find(line[j]) == std::string_view::npos) ++j;
      out.push_back(line.substr(i, j - i));
      i = j;
    }
    return out;
  }
  std::size_t start = 0;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || delimiters.find(line[i]) != std::string_view::npos) {
      out.push_back(trim(line.substr(start, i - start)));
      start = i + 1;
    }
  }
  return out;
}

std::string shownField(std::string_view text) {
  // Control bytes escaped (a NUL cut the message off, UTF-16 text showed as a stray byte) and a
  // long field cut (a 20 MB field was echoed whole on stderr).
  constexpr std::size_t kShown = 80;
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < kShown; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 || c == 0x7F) {
      static const char* const kHex = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  if (text.size() > kShown) out += "... (" + std::to_string(text.size()) + " characters)";
  return out;
}

double parseFiniteDouble(std::string_view text, const std::string& path, std::size_t line,
                         std::size_t field, const char* name) {
  const std::string prefix =
      where(path, line) + "field " + std::to_string(field) + " (" + name + "): ";
  if (text.empty()) throw ParseError(prefix + "empty, expected a number");
  std::string_view t = text;
  if (t.front() == '+') t.remove_prefix(1);
  double v = 0.0;
  const auto res = std::from_chars(t.data(), t.data() + t.size(), v);
  if (res.ec == std::errc::result_out_of_range)
    throw ParseError(prefix + "'" + shownField(text) + "' is out of range");
  if (res.ec != std::errc() || res.ptr != t.data() + t.size())
    throw ParseError(prefix + "'" + shownField(text) + "' is not a number");
  if (!std::isfinite(v)) throw ParseError(prefix + "'" + shownField(text) + "' is not finite");
  return v;
}

std::string formatDouble(double v) { return formatNumber(v); }

void writeFileAtomically(const std::string& path, const std::string& content) {
  writeAtomically(path, content);
}

bool sameFile(const std::string& a, const std::string& b) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  return fs::weakly_canonical(fs::absolute(a, ec), ec) ==
         fs::weakly_canonical(fs::absolute(b, ec), ec);
}

}  // namespace lhmp::io
