#include "Progress.hpp"

#include <unistd.h>

#include <cmath>
#include <iostream>

namespace lhmp::app {
namespace {

constexpr int kBarWidth = 24;
constexpr double kRedrawInterval_s = 0.1;  // a terminal bar is redrawn at most this often

std::string formatRate(double per_s) {
  if (!std::isfinite(per_s) || per_s <= 0.0) return "?";
  char buf[32];
  if (per_s >= 100.0)
    std::snprintf(buf, sizeof buf, "%.0f", per_s);
  else
    std::snprintf(buf, sizeof buf, "%.3g", per_s);
  return buf;
}

}  // namespace

bool& quietFlag() {
  static bool quiet = false;
  return quiet;
}
void setQuiet(bool quiet) { quietFlag() = quiet; }
bool isQuiet() { return quietFlag(); }

bool stderrIsTerminal() { return ::isatty(::fileno(stderr)) == 1; }

std::ostream& info() {
  static std::ostream null_stream(nullptr);  // no buffer: every write is dropped
  return isQuiet() ? null_stream : std::cerr;
}

std::string formatSeconds(double s) {
  if (!std::isfinite(s) || s < 0.0) return "?";
  char buf[32];
  if (s < 10.0) {
    std::snprintf(buf, sizeof buf, "%.1f s", s);
  } else if (s < 60.0) {
    std::snprintf(buf, sizeof buf, "%.0f s", s);
  } else {
    const long t = std::lround(s);
    if (t < 3600)
      std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
    else
      std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  }
  return buf;
}

ProgressReporter::ProgressReporter(std::string label, std::string unit)
    : ProgressReporter(std::move(label), std::move(unit), isQuiet() ? nullptr : stderr,
                       stderrIsTerminal()) {}

ProgressReporter::ProgressReporter(std::string label, std::string unit, std::FILE* out,
                                   bool terminal)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      out_(out),
      terminal_(terminal),
      t0_(Clock::now()) {}

ProgressReporter::~ProgressReporter() {
  // An unfinished bar (an error stopped the work): end its line so the message starts fresh.
  if (out_ && bar_open_) {
    std::fputc('\n', out_);
    std::fflush(out_);
  }
}

bool ProgressReporter::dueAsLine(std::size_t done, std::size_t total) {
  if (done >= total) return true;
  const long decile = static_cast<long>(10.0 * static_cast<double>(done) / total);
  if (decile <= shown_decile_) return false;
  shown_decile_ = decile;
  return true;
}

void ProgressReporter::update(std::size_t done, std::size_t total) {
  if (!out_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_ || (done < shown_done_ && done < total)) return;
  if (done > total) done = total;
  const double el = std::chrono::duration<double>(Clock::now() - t0_).count();
  if (terminal_) {
    if (done < total && last_draw_s_ >= 0.0 && el - last_draw_s_ < kRedrawInterval_s) return;
    last_draw_s_ = el;
    shown_done_ = done;
    drawBar(done, total, el);
  } else {
    if (!dueAsLine(done, total)) return;
    shown_done_ = done;
    writeLine(done, total, el);
  }
  if (done >= total) finished_ = true;
}

void ProgressReporter::step(std::size_t done, std::size_t total, const std::string& message) {
  if (!out_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (!terminal_ && !dueAsLine(done, total)) {
    pending_ = message;
    return;
  }
  pending_.clear();
  std::fprintf(out_, "%s\n", message.c_str());
  std::fflush(out_);
}

void ProgressReporter::finish() {
  if (!out_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (pending_.empty()) return;
  std::fprintf(out_, "%s\n", pending_.c_str());
  std::fflush(out_);
  pending_.clear();
}

void ProgressReporter::drawBar(std::size_t done, std::size_t total, double el) {
  const double frac = total > 0 ? static_cast<double>(done) / total : 1.0;
  const int filled = static_cast<int>(frac * kBarWidth);
  const std::string bar = std::string(filled, '#') + std::string(kBarWidth - filled, '-');
  const double eta = done > 0 ? el * static_cast<double>(total - done) / done : NAN;
  // "\x1b[K" clears what a longer previous draw left on the line.
  std::fprintf(out_, "\r%s [%s] %3.0f %% %zu/%zu  %s %s/s  %s%s\x1b[K", label_.c_str(), bar.c_str(),
               100.0 * frac, done, total, formatRate(el > 0 ? done / el : NAN).c_str(),
               unit_.c_str(), done >= total ? "in " : "ETA ",
               (done >= total ? formatSeconds(el) : formatSeconds(eta)).c_str());
  bar_open_ = done < total;
  if (done >= total) std::fputc('\n', out_);
  std::fflush(out_);
}

void ProgressReporter::writeLine(std::size_t done, std::size_t total, double el) {
  const double pct = total > 0 ? 100.0 * static_cast<double>(done) / total : 100.0;
  const double eta = done > 0 ? el * static_cast<double>(total - done) / done : NAN;
  std::fprintf(out_, "%s %zu/%zu (%.0f %%), %s, %s %s/s%s%s\n", label_.c_str(), done, total, pct,
               formatSeconds(el).c_str(), formatRate(el > 0 ? done / el : NAN).c_str(),
               unit_.c_str(), done >= total ? "" : ", ETA ",
               done >= total ? "" : formatSeconds(eta).c_str());
  std::fflush(out_);
}

}  // namespace lhmp::app
