/// @file atomic_file.hpp
/// Writing files so that a failure never leaves half of one, nor some of a set written and
/// others not.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace pantilt::io {

/// Files written all or none: stage() writes each one's content to a temporary file beside
/// it (NAME.tmp-PID-N), flushed to disk; commit() renames them all into place; destroyed
/// without a commit, the temporaries are removed and no file was touched.
/// - A symlink is written through: its target is replaced and the link stays.
/// - An existing path that is not a regular file (a directory, a device, a pipe) is refused.
/// - Temporaries of this naming left by a process that is no longer running (killed mid-write)
///   beside the target are removed, the first time a process writes that target.
/// stage() and commit() throw FileError naming the file.
class AtomicWrites {
 public:
  AtomicWrites() = default;
  AtomicWrites(const AtomicWrites&) = delete;
  AtomicWrites& operator=(const AtomicWrites&) = delete;
  ~AtomicWrites();

  void stage(const std::filesystem::path& path, const std::string& content);
  /// Renames every staged file into place, in the order staged.
  void commit();

 private:
  struct Staged {
    std::filesystem::path named;      ///< as given, for messages
    std::filesystem::path target;     ///< the file replaced (a symlink's target)
    std::filesystem::path temporary;
  };
  std::vector<Staged> staged_;
};

/// One file, atomically (AtomicWrites with one file): throws FileError and leaves any earlier
/// file untouched on failure.
void write_file_atomically(const std::filesystem::path& path, const std::string& content);

}  // namespace pantilt::io
