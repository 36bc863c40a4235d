#include "lhmp/io/TextFile.hpp"

#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <system_error>

#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"

namespace lhmp::io {

std::string where(const std::string& path, std::size_t line) {
  return path + ":" + std::to_string(line) + ": ";
}

LineReader::LineReader(const std::string& path) : path_(path), buf_(1 << 20) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw IoError(path + ": is a directory, not a file");
  // gzopen reads plain files transparently, so one code path serves both.
  gz_ = gzopen(path.c_str(), "rb");
  if (!gz_) throw IoError(path + ": cannot open (" + std::strerror(errno) + ")");
  gzbuffer(static_cast<gzFile>(gz_), 1 << 18);
}

LineReader::~LineReader() {
  if (gz_) gzclose(static_cast<gzFile>(gz_));
}

bool LineReader::fill() {
  if (eof_) return false;
  if (pos_ > 0) {
    std::memmove(buf_.data(), buf_.data() + pos_, end_ - pos_);
    end_ -= pos_;
    pos_ = 0;
  }
  if (end_ == buf_.size()) buf_.resize(buf_.size() * 2);
  const int n = gzread(static_cast<gzFile>(gz_), buf_.data() + end_,
                       static_cast<unsigned>(buf_.size() - end_));
  if (n < 0) {
    int err = 0;
    const char* msg = gzerror(static_cast<gzFile>(gz_), &err);
    throw IoError(path_ + ": read error after line " + std::to_string(line_no_) + " (" +
                  (msg ? msg : "unknown") + ")");
  }
  if (n == 0) {
    eof_ = true;
    return false;
  }
  end_ += static_cast<std::size_t>(n);
  return true;
}

bool LineReader::next(std::string& line) {
  std::string_view v;
  if (!next(v)) return false;
  line.assign(v.data(), v.size());
  return true;
}

bool LineReader::next(std::string_view& line) {
  for (;;) {
    const char* begin = buf_.data() + pos_;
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
      const char* b = buf_.data() + pos_;
      if (len > 0 && b[len - 1] == '\r') --len;
      line = std::string_view(b, len);
      pos_ = end_;
      ++line_no_;
      return true;
    }
  }
}

std::string readWholeFile(const std::string& path) {
  LineReader r(path);
  std::string out, line;
  while (r.next(line)) {
    out += line;
    out += '\n';
  }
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
    throw ParseError(prefix + "'" + std::string(text) + "' is out of range");
  if (res.ec != std::errc() || res.ptr != t.data() + t.size())
    throw ParseError(prefix + "'" + std::string(text) + "' is not a number");
  if (!std::isfinite(v)) throw ParseError(prefix + "'" + std::string(text) + "' is not finite");
  return v;
}

std::string formatDouble(double v) { return formatNumber(v); }

void writeFileAtomically(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::random_device rd;
  const fs::path tmp = dir / ("." + target.filename().string() + ".tmp" +
                              std::to_string(::getpid()) + "." + std::to_string(rd()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError(path + ": cannot write (temporary file " + tmp.string() + ")");
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw IoError(path + ": write failed");
    }
  }
  // fsync so a crash after the rename cannot leave an empty file under the final name.
  if (FILE* f = std::fopen(tmp.c_str(), "rb")) {
    ::fsync(fileno(f));
    std::fclose(f);
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw IoError(path + ": cannot rename temporary file into place");
  }
}

}  // namespace lhmp::io
