// Atomic writes (atomic_file.hpp): all or none of a set; through a symlink to its target;
// never over a directory or a device; stale temporaries of a killed writer removed, a running
// writer's kept.
#include "pantilt/io/atomic_file.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "pantilt/core/error.hpp"
#include "support/run_tool.hpp"
#include "support/temp_dir.hpp"

namespace pantilt::io {
namespace {

namespace fs = std::filesystem;

using testing::slurp;

std::vector<std::string> names_in(const fs::path& directory) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(directory)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(AtomicWrites, AllOrNone) {
  testing::TempDir dir;
  std::ofstream(dir.path() / "a.txt") << "old a";
  std::ofstream(dir.path() / "b.txt") << "old b";
  {
    AtomicWrites writes;
    writes.stage(dir.path() / "a.txt", "new a");
    EXPECT_THROW(writes.stage(dir.path() / "missing" / "c.txt", "c"), FileError);
  }  // not committed: nothing replaced, no temporary left
  EXPECT_EQ(slurp(dir.path() / "a.txt"), "old a");
  EXPECT_EQ(names_in(dir.path()), (std::vector<std::string>{"a.txt", "b.txt"}));
  AtomicWrites writes;
  writes.stage(dir.path() / "a.txt", "new a");
  writes.stage(dir.path() / "b.txt", "new b");
  EXPECT_EQ(slurp(dir.path() / "a.txt"), "old a");  // staged, not yet in place
  writes.commit();
  EXPECT_EQ(slurp(dir.path() / "a.txt"), "new a");
  EXPECT_EQ(slurp(dir.path() / "b.txt"), "new b");
  EXPECT_EQ(names_in(dir.path()), (std::vector<std::string>{"a.txt", "b.txt"}));
}

TEST(AtomicWrites, ThroughASymlinkToItsTargetNeverOverADirectoryOrDevice) {
  testing::TempDir dir;
  fs::create_directory(dir.path() / "real");
  std::ofstream(dir.path() / "real" / "calib.yaml") << "old";
  fs::create_symlink("real/calib.yaml", dir.path() / "link.yaml");
  fs::create_symlink("link.yaml", dir.path() / "link2.yaml");
  write_file_atomically(dir.path() / "link2.yaml", "new");
  EXPECT_TRUE(fs::is_symlink(dir.path() / "link.yaml"));
  EXPECT_TRUE(fs::is_symlink(dir.path() / "link2.yaml"));
  EXPECT_EQ(slurp(dir.path() / "real" / "calib.yaml"), "new");
  // A dangling symlink creates its target.
  fs::create_symlink("real/new.yaml", dir.path() / "dangling.yaml");
  write_file_atomically(dir.path() / "dangling.yaml", "made");
  EXPECT_EQ(slurp(dir.path() / "real" / "new.yaml"), "made");
  try {
    write_file_atomically(dir.path() / "real", "x");
    ADD_FAILURE() << "a directory replaced";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("real: is a directory: not replaced"), std::string::npos) << e.what();
  }
  try {
    write_file_atomically("/dev/null", "x");
    ADD_FAILURE() << "a device replaced";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/null: is not a regular file (a device or a pipe): not replaced"),
              std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
}

TEST(AtomicWrites, StaleTemporariesOfAKilledWriterAreRemovedARunningOnesKept) {
  testing::TempDir dir;
  // A pid that has surely ended: a child that exited, reaped.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);
  const std::string dead = "out.yaml.tmp-" + std::to_string(child) + "-3";
  const std::string running = "out.yaml.tmp-" + std::to_string(::getppid()) + "-0";  // the shell or ctest
  for (const std::string& name : {dead, running, std::string("out.yaml.tmp-notes"), std::string("other.yaml.tmp-1-1")}) {
    std::ofstream(dir.path() / name) << "left";
  }
  write_file_atomically(dir.path() / "out.yaml", "new");
  EXPECT_EQ(names_in(dir.path()),
            (std::vector<std::string>{"other.yaml.tmp-1-1", "out.yaml", running, "out.yaml.tmp-notes"}));
}

}  // namespace
}  // namespace pantilt::io
