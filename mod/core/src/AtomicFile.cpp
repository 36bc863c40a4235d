#include "lhmp/mod/AtomicFile.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <random>

#include "lhmp/mod/Error.hpp"

namespace lhmp {
namespace {

constexpr std::size_t kBufferBytes = std::size_t{1} << 20;

std::string folderOf(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? std::string("/") : path.substr(0, slash);
}

std::string nameOf(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// The temporaries being written, for removeTemporaryFiles() in a signal handler: fixed slots (no
// allocation, no lock), each claimed by one writer; `live` is set after the name is in place and
// cleared before the slot is given back, so the handler reads only whole names.
constexpr int kTempSlots = 64;
struct TempSlot {
  std::atomic<bool> claimed{false};
  std::atomic<bool> live{false};
  char path[4096];
};
TempSlot g_temps[kTempSlots];

int registerTemp(const std::string& path) {
  if (path.size() >= sizeof(TempSlot::path)) return -1;
  for (int i = 0; i < kTempSlots; ++i) {
    bool free = false;
    if (!g_temps[i].claimed.compare_exchange_strong(free, true)) continue;
    std::memcpy(g_temps[i].path, path.c_str(), path.size() + 1);
    g_temps[i].live.store(true, std::memory_order_release);
    return i;
  }
  return -1;  // more than kTempSlots at once: that one is not removed on a signal
}

void unregisterTemp(int& slot) {
  if (slot < 0) return;
  g_temps[slot].live.store(false, std::memory_order_release);
  g_temps[slot].claimed.store(false, std::memory_order_release);
  slot = -1;
}

extern "C" void onInterrupt(int sig) {
  static const char plain[] = "lhmp: interrupted\n";
  static const char removed[] =
      "lhmp: interrupted; the file it was writing keeps its old content (its temporary "
      "removed)\n";
  if (removeTemporaryFiles() > 0)
    (void)!::write(STDERR_FILENO, removed, sizeof removed - 1);
  else
    (void)!::write(STDERR_FILENO, plain, sizeof plain - 1);
  // SA_RESETHAND restored the default action: raised again on return, the process ends by the
  // signal (exit status 128 + sig to a shell), as without the handler.
  ::raise(sig);
}

}  // namespace

int removeTemporaryFiles() noexcept {
  int n = 0;
  for (auto& t : g_temps)
    if (t.live.load(std::memory_order_acquire) && ::unlink(t.path) == 0) ++n;
  return n;
}

void removeTemporaryFilesOnSignals() {
  struct sigaction sa {};
  sa.sa_handler = onInterrupt;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    // A signal the caller ignores (nohup's SIGHUP) stays ignored.
    if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    ::sigaction(sig, &sa, nullptr);
  }
}

AtomicFile::AtomicFile(const std::string& path) : path_(path), target_(path) {
  if (path.empty()) throw IoError("cannot write a file without a name");
  struct stat st {};
  bool exists = ::stat(path.c_str(), &st) == 0;  // follows a symbolic link
  struct stat lst {};
  if (::lstat(path.c_str(), &lst) == 0 && S_ISLNK(lst.st_mode)) {
    if (!exists) fail("a symbolic link to a missing file", 0);
    if (S_ISREG(st.st_mode)) {  // replace the file it points to, keep the link
      char resolved[PATH_MAX];
      if (!::realpath(path.c_str(), resolved)) fail("", errno);
      target_ = resolved;
    }
  }
  if (exists && S_ISDIR(st.st_mode)) fail("is a directory", 0);
  if (exists && !S_ISREG(st.st_mode)) {  // a device, FIFO or socket: written in place
    fd_ = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd_ < 0) fail("", errno);
    return;
  }
  std::random_device rd;
  tmp_ = folderOf(target_) + "/." + nameOf(target_) + ".tmp" + std::to_string(::getpid()) + "." +
         std::to_string(rd());
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd_ < 0) {
    const int e = errno;
    tmp_.clear();  // not created: nothing to remove
    if (e == ENOENT) fail("its folder '" + folderOf(target_) + "' does not exist", 0);
    fail("", e);
  }
  slot_ = registerTemp(tmp_);
  // The replaced file's permission bits (0640 stays 0640), best effort.
  if (exists) (void)::fchmod(fd_, st.st_mode & 07777);
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  if (fd_ >= 0) ::close(fd_);
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
  unregisterTemp(slot_);
}

void AtomicFile::write(std::string_view bytes) {
  if (committed_) throw IoError(path_ + ": written after commit (a bug)");
  if (buffer_.size() + bytes.size() > kBufferBytes) flushBuffer();
  if (bytes.size() >= kBufferBytes)
    writeAll(bytes.data(), bytes.size());  // large pieces straight through
  else
    buffer_.append(bytes.data(), bytes.size());
}

void AtomicFile::writeAll(const char* p, std::size_t left) {
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("", errno);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

void AtomicFile::flushBuffer() {
  writeAll(buffer_.data(), buffer_.size());
  buffer_.clear();
}

namespace {
thread_local OutputBatch* current_batch = nullptr;
}  // namespace

void AtomicFile::prepare() {
  if (committed_ || prepared_) return;
  flushBuffer();
  // fsync so that a crash after the rename cannot leave an empty file under the final name
  // (a device in place has nothing to sync: a pipe or terminal refuses it).
  if (!tmp_.empty() && ::fsync(fd_) != 0) fail("", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("", errno);
  prepared_ = true;
}

void AtomicFile::publish() {
  if (committed_) return;
  prepare();
  if (!tmp_.empty() && ::rename(tmp_.c_str(), target_.c_str()) != 0) fail("", errno);
  unregisterTemp(slot_);
  committed_ = true;
}

void AtomicFile::commit() {
  if (committed_) return;
  prepare();
  if (!current_batch) {
    publish();
    return;
  }
  // The batch renames it: the prepared file moves into the batch (its owner may go away first).
  auto moved = std::unique_ptr<AtomicFile>(new AtomicFile(Adopted{}));
  moved->path_ = path_;
  moved->target_ = target_;
  moved->tmp_ = std::move(tmp_);
  moved->slot_ = slot_;
  moved->prepared_ = true;
  tmp_.clear();
  slot_ = -1;
  committed_ = true;
  current_batch->files_.push_back(std::move(moved));
}

OutputBatch::OutputBatch() : previous_(current_batch) { current_batch = this; }

OutputBatch::~OutputBatch() {
  current_batch = previous_;
  files_.clear();  // uncommitted: each removes its temporary
}

void OutputBatch::commit() {
  current_batch = previous_;  // later writes are the caller's own again
  for (auto& f : files_) f->publish();
  files_.clear();
}

void AtomicFile::fail(const std::string& what, int error) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
  unregisterTemp(slot_);
  tmp_.clear();
  committed_ = true;  // nothing left to clean up
  throw IoError(path_ + ": cannot write: " + (what.empty() ? std::strerror(error) : what));
}

void writeAtomically(const std::string& path, std::string_view bytes) {
  AtomicFile f(path);
  f.write(bytes);
  f.commit();
}

}  // namespace lhmp
