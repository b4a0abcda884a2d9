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

/// A path a tool reads or writes, with what it is for ("--report", "the dataset's frames.csv").
/// A `tree` stands for everything under a directory (a dataset's images).
struct NamedPath {
  std::filesystem::path path;
  std::string role;
  bool tree = false;
};

/// Throws InputError, naming both roles, when two outputs are one file or an output is one of
/// the inputs (or lies in an input tree): the tool would write one over the other, or over
/// what it reads. Paths are compared as the writes would resolve them: through symlinks
/// (AtomicWrites writes a link's target), "..", and hard links of existing files. Empty paths
/// (options not given) are skipped. To be called before any work.
void check_output_paths(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs);

/// One file, atomically (AtomicWrites with one file): throws FileError and leaves any earlier
/// file untouched on failure.
void write_file_atomically(const std::filesystem::path& path, const std::string& content);

}  // namespace pantilt::io
