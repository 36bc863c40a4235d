#pragma once
// Every file lhmp writes goes through this: the destination is never left half-written, and
// nothing that stood under its name is lost on failure (docs/reliability.md, "Outputs").
//
// - A regular file (or a name not taken yet) is written to a hidden temporary file beside it
//   (".NAME.tmpPID.RANDOM"), flushed, fsync'd and renamed over the destination by commit(). An
//   existing file's permission bits are kept. A writer destroyed without commit() removes its
//   temporary file and leaves the destination as it was.
// - A symbolic link is followed: the file it points to is replaced (atomically, beside it) and
//   the link is kept.
// - A name that is not a regular file (a character device such as /dev/stdout or /dev/null, a
//   FIFO, a socket) is written in place, without a temporary file or a rename.
// Errors are IoError "PATH: cannot write: REASON" with the system's reason ("No space left on
// device", "Read-only file system", ...), naming the destination as the user gave it.

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace lhmp {

class AtomicFile {
 public:
  /// Opens the temporary file (or the device); throws IoError.
  explicit AtomicFile(const std::string& path);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();

  /// Appends bytes (buffered); throws IoError.
  void write(std::string_view bytes);
  /// Flushes, fsyncs and puts the file under its name; throws IoError (the temporary removed).
  /// While an OutputBatch is current on this thread, the rename waits for the batch's commit.
  void commit();
  /// commit() in two steps: everything but the rename (the file complete beside its name) ...
  void prepare();
  /// ... and the rename (or nothing, for a device written in place).
  void publish();

  const std::string& path() const { return path_; }

 private:
  friend class OutputBatch;
  struct Adopted {};
  explicit AtomicFile(Adopted) {}
  void flushBuffer();
  void writeAll(const char* bytes, std::size_t n);
  [[noreturn]] void fail(const std::string& what, int error);

  std::string path_;    // as given
  std::string target_;  // the file replaced (a symlink's target) or the device written
  std::string tmp_;     // empty when writing a device in place
  std::string buffer_;
  int fd_ = -1;
  int slot_ = -1;  // its entry for removeTemporaryFiles()
  bool prepared_ = false;
  bool committed_ = false;
};

/// Removes every temporary file an AtomicFile is writing now (async-signal-safe: for a signal
/// handler; the destinations are untouched). Returns how many it removed.
int removeTemporaryFiles() noexcept;

/// For a program's main (the lhmp CLI): SIGINT, SIGTERM and SIGHUP (unless ignored) remove the
/// temporaries being written (removeTemporaryFiles), say so on stderr and end the process by the
/// same signal. Without it an interrupted write left its ".NAME.tmpPID.N" beside the output.
void removeTemporaryFilesOnSignals();

/// All or nothing for a command's final outputs (a JSON summary beside its CSVs and pictures):
/// while it lives, every AtomicFile::commit() and writeAtomically() on this thread writes its
/// file completely beside its name but leaves the rename to the batch's commit(), which renames
/// them all, in the order written. A batch destroyed without commit() (an exception: a full disk
/// on the third file) removes every temporary, so no destination has changed. Not for files that
/// are read back before the batch commits, nor for checkpoints (they must land at once).
class OutputBatch {
 public:
  OutputBatch();
  OutputBatch(const OutputBatch&) = delete;
  OutputBatch& operator=(const OutputBatch&) = delete;
  ~OutputBatch();
  /// Renames every file into place; throws IoError if one cannot be (the rest still removed).
  void commit();

 private:
  friend class AtomicFile;
  std::vector<std::unique_ptr<AtomicFile>> files_;
  OutputBatch* previous_;
};

/// AtomicFile in one call: writes `bytes` to `path` and commits.
void writeAtomically(const std::string& path, std::string_view bytes);

}  // namespace lhmp
