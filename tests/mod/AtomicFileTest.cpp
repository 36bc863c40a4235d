// The one writer of every output (lhmp/mod/AtomicFile.hpp): temporary + rename for regular files,
// links followed, devices and FIFOs written in place, the system's reason in every error, and
// OutputBatch's all-or-none.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "lhmp/mod/AtomicFile.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("lhmp_atomic_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Every name in the folder (hidden temporaries included).
std::vector<std::string> names(const fs::path& d) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(d)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(AtomicFile, WritesInPiecesAndLeavesNoTemporary) {
  const fs::path d = freshDir("pieces");
  {
    AtomicFile f((d / "a.csv").string());
    f.write("x,y\n");
    f.write(std::string(3u << 20, 'z'));  // more than the buffer: written straight through
    f.write("\n");
    EXPECT_FALSE(fs::exists(d / "a.csv")) << "under its name before commit()";
    f.commit();
  }
  const std::string text = readAll(d / "a.csv");
  EXPECT_EQ(text.size(), 4u + (3u << 20) + 1u);
  EXPECT_EQ(text.substr(0, 4), "x,y\n");
  EXPECT_EQ(names(d), std::vector<std::string>{"a.csv"});
}

TEST(AtomicFile, WithoutCommitTheOldFileStaysAndTheTemporaryGoes) {
  const fs::path d = freshDir("abandon");
  { std::ofstream(d / "a.json") << "old"; }
  {
    AtomicFile f((d / "a.json").string());
    f.write("new");
  }
  EXPECT_EQ(readAll(d / "a.json"), "old");
  EXPECT_EQ(names(d), std::vector<std::string>{"a.json"});
}

TEST(AtomicFile, KeepsTheReplacedFilesModeAndSymbolicLinks) {
  const fs::path d = freshDir("mode");
  { std::ofstream(d / "secret.json") << "old"; }
  ::chmod((d / "secret.json").c_str(), 0640);
  writeAtomically((d / "secret.json").string(), "new");
  EXPECT_EQ(readAll(d / "secret.json"), "new");
  EXPECT_EQ(fs::status(d / "secret.json").permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  // A link to a file in another folder: the file is replaced there, the link kept (before, the
  // link was replaced by a regular file and its target left stale).
  fs::create_directories(d / "real");
  { std::ofstream(d / "real" / "t.json") << "old"; }
  fs::create_symlink(d / "real" / "t.json", d / "link.json");
  writeAtomically((d / "link.json").string(), "new");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(d / "link.json")));
  EXPECT_EQ(readAll(d / "real" / "t.json"), "new");
  EXPECT_EQ(names(d / "real"), std::vector<std::string>{"t.json"});
  // A link to nothing is refused, naming the link.
  fs::create_symlink(d / "missing.json", d / "dangling.json");
  try {
    writeAtomically((d / "dangling.json").string(), "x");
    FAIL() << "a dangling link written";
  } catch (const IoError& e) {
    EXPECT_THAT(e.what(), HasSubstr("dangling.json: cannot write: a symbolic link to a missing"));
  }
  EXPECT_FALSE(fs::exists(d / "missing.json"));
}

TEST(AtomicFile, DevicesAndFifosAreWrittenInPlace) {
  // /dev/null: written, and still a device afterwards (a rename replaced it before, as root).
  writeAtomically("/dev/null", "nothing");
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  if (fs::is_character_file("/dev/full")) {
    try {
      writeAtomically("/dev/full", "x");
      FAIL() << "/dev/full took a write";
    } catch (const IoError& e) {
      EXPECT_THAT(e.what(), HasSubstr("/dev/full: cannot write: No space left on device"));
    }
    EXPECT_TRUE(fs::is_character_file("/dev/full"));
  }
  const fs::path d = freshDir("fifo");
  const fs::path fifo = d / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string got;
  std::thread reader([&] { got = readAll(fifo); });
  writeAtomically(fifo.string(), "through the pipe");
  reader.join();
  EXPECT_EQ(got, "through the pipe");
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_EQ(names(d), std::vector<std::string>{"pipe"});
}

TEST(AtomicFile, ErrorsNameTheFileAndTheReason) {
  const fs::path d = freshDir("errors");
  try {
    writeAtomically((d / "no" / "such" / "a.json").string(), "x");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_THAT(e.what(), HasSubstr("a.json: cannot write: its folder '"));
    EXPECT_THAT(e.what(), HasSubstr("no/such' does not exist"));
  }
  try {
    writeAtomically(d.string(), "x");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_THAT(e.what(), HasSubstr(": cannot write: is a directory"));
  }
}

TEST(OutputBatch, AllOrNone) {
  const fs::path d = freshDir("batch");
  for (const char* n : {"a.json", "b.csv", "c.png"}) std::ofstream(d / n) << "old";
  // A failure on the third output: the first two have not changed and no temporary is left.
  try {
    OutputBatch batch;
    writeAtomically((d / "a.json").string(), "new a");
    {
      AtomicFile b((d / "b.csv").string());  // committed, then its owner goes away
      b.write("new b");
      b.commit();
    }
    EXPECT_EQ(readAll(d / "a.json"), "old") << "renamed before the batch's commit";
    writeAtomically((d / "missing" / "c.png").string(), "new c");  // throws
    batch.commit();
    FAIL() << "no error";
  } catch (const IoError&) {
  }
  for (const char* n : {"a.json", "b.csv", "c.png"}) EXPECT_EQ(readAll(d / n), "old") << n;
  EXPECT_EQ(names(d), (std::vector<std::string>{"a.json", "b.csv", "c.png"}));
  // Committed: every file at once.
  {
    OutputBatch batch;
    writeAtomically((d / "a.json").string(), "new a");
    AtomicFile b((d / "b.csv").string());
    b.write("new b");
    b.commit();
    batch.commit();
  }
  EXPECT_EQ(readAll(d / "a.json"), "new a");
  EXPECT_EQ(readAll(d / "b.csv"), "new b");
  EXPECT_EQ(names(d), (std::vector<std::string>{"a.json", "b.csv", "c.png"}));
  // After the batch, writes land at once again.
  writeAtomically((d / "c.png").string(), "new c");
  EXPECT_EQ(readAll(d / "c.png"), "new c");
}

// A signal while a file is being written: the temporary is removed, the destination keeps its
// old content, and the process still ends by that signal (before, ".NAME.tmpPID.N" was left
// behind after every Ctrl-C in a write). In a child process, which installs the handlers.
TEST(AtomicFile, ASignalRemovesTheTemporaryBeingWritten) {
  const fs::path d = freshDir("signal");
  std::ofstream(d / "out.json") << "old";
  // Without a signal: removeTemporaryFiles() removes the live temporary, nothing else.
  {
    AtomicFile f((d / "a.txt").string());
    f.write("partial");
    ASSERT_EQ(names(d).size(), 2u);  // out.json and the temporary
    EXPECT_EQ(removeTemporaryFiles(), 1);
    EXPECT_EQ(names(d), (std::vector<std::string>{"out.json"}));
  }
  for (const int sig : {SIGINT, SIGTERM}) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      removeTemporaryFilesOnSignals();
      AtomicFile f((d / "out.json").string());
      f.write("new, half written");
      ::raise(sig);
      std::_Exit(0);  // not reached
    }
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << status;
    EXPECT_EQ(readAll(d / "out.json"), "old");
    EXPECT_EQ(names(d), (std::vector<std::string>{"out.json"})) << "signal " << sig;
  }
  // A committed file is not a temporary any more: a later removal leaves it.
  {
    AtomicFile f((d / "b.txt").string());
    f.write("b");
    f.commit();
  }
  EXPECT_EQ(removeTemporaryFiles(), 0);
  EXPECT_EQ(readAll(d / "b.txt"), "b");
}

}  // namespace
}  // namespace lhmp
