#pragma once
// Progress and informational messages of the lhmp subcommands, on stderr. On a terminal a
// progress bar (count, percentage, rate, ETA) is redrawn in place with '\r'; otherwise (a log
// file, a pipe) plain lines are written at about every 10 % and at the end, so a log holds one
// update per line. The common --quiet flag (CommonOptions) silences both; errors and the results
// on stdout are never silenced.

#include <chrono>
#include <cstdio>
#include <mutex>
#include <ostream>
#include <string>

namespace lhmp::app {

/// Set by the common --quiet flag before a command runs.
void setQuiet(bool quiet);
bool isQuiet();
/// The variable the --quiet flags of the subcommands bind to.
bool& quietFlag();

/// True if stderr is a terminal (isatty).
bool stderrIsTerminal();

/// stderr, or a stream that drops everything under --quiet: for informational messages
/// ("build: 1234 samples from 2 file(s)").
std::ostream& info();

/// Reports the progress of one counted task ("build: CLiFF locations 120/2741").
class ProgressReporter {
 public:
  /// label starts every update; unit names what is counted, for the rate ("locations/s").
  /// Writes to stderr, as a bar if it is a terminal; nothing under --quiet.
  ProgressReporter(std::string label, std::string unit);
  /// Explicit stream (nullptr = silent) and mode.
  ProgressReporter(std::string label, std::string unit, std::FILE* out, bool terminal);
  ~ProgressReporter();
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  /// done of total finished. Thread-safe; an update older than one already shown is ignored, and
  /// so is everything after the final (done == total) one.
  void update(std::size_t done, std::size_t total);
  void operator()(std::size_t done, std::size_t total) { update(done, total); }

  /// A step that has its own message line (a training epoch with its losses): on a terminal
  /// every step's line is printed; otherwise the lines at about every 10 % and the last one.
  void step(std::size_t done, std::size_t total, const std::string& message);
  /// Ends the steps: in a log, prints the last step's line if it was skipped (work that stopped
  /// before its planned total, as training does when it stops early).
  void finish();

 private:
  using Clock = std::chrono::steady_clock;
  void drawBar(std::size_t done, std::size_t total, double elapsed_s);
  void writeLine(std::size_t done, std::size_t total, double elapsed_s);
  bool dueAsLine(std::size_t done, std::size_t total);

  std::string label_;
  std::string unit_;
  std::FILE* out_;
  bool terminal_;
  Clock::time_point t0_;
  std::mutex mutex_;
  std::size_t shown_done_ = 0;
  long shown_decile_ = 0;
  double last_draw_s_ = -1.0;
  bool finished_ = false;
  bool bar_open_ = false;  // a bar line without its newline yet
  std::string pending_;    // the last step's line, when it was not printed
};

/// "0.4 s", "12 s", "3:05", "1:02:03"; "?" when unknown.
std::string formatSeconds(double s);

}  // namespace lhmp::app
