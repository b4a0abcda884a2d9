// Atomic file writes (atomic_file.hpp): each content goes to a temporary file beside its
// target, is flushed to disk, and is renamed over the target once all are written, so a
// reader sees the old files or the new ones, never half of one.
#include "pantilt/io/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <set>
#include <string>

#include "pantilt/core/error.hpp"

namespace pantilt::io {

namespace {

namespace fs = std::filesystem;

/// The file a write to `path` replaces: `path`, or the file its symlinks lead to.
fs::path write_target(const fs::path& path) {
  fs::path target = path;
  for (int hop = 0; hop < 40; ++hop) {
    std::error_code error;
    if (!fs::is_symlink(fs::symlink_status(target, error))) return target;
    const fs::path link = fs::read_symlink(target, error);
    if (error) throw FileError(path.string() + ": cannot read the symlink " + target.string() + ": " + error.message());
    target = link.is_absolute() ? link : target.parent_path() / link;
  }
  throw FileError(path.string() + ": too many levels of symlinks");
}

/// Removes NAME.tmp-PID-N files beside `target` whose process is gone, once per target and
/// process (a writer killed mid-write leaves its temporary behind).
void remove_stale_temporaries(const fs::path& target) {
  static std::mutex mutex;
  static std::set<std::string> cleaned;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (!cleaned.insert(target.string()).second) return;
  }
  const std::string prefix = target.filename().string() + ".tmp-";
  std::error_code error;
  const fs::path directory = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  for (fs::directory_iterator it(directory, error), end; !error && it != end; it.increment(error)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::size_t dash = name.find('-', prefix.size());
    if (dash == std::string::npos || dash == prefix.size() ||
        name.find_first_not_of("0123456789", prefix.size()) != dash ||
        name.find_first_not_of("0123456789", dash + 1) != std::string::npos || dash + 1 == name.size()) {
      continue;  // not our naming
    }
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid <= 0 || pid == ::getpid() || (::kill(pid_t(pid), 0) == 0 || errno != ESRCH)) continue;  // still running
    std::error_code ignored;
    if (fs::is_regular_file(fs::symlink_status(it->path(), ignored))) fs::remove(it->path(), ignored);
  }
}

/// Where a path leads: its symlinks followed to the file written, then made absolute and
/// normal through the existing part of it.
fs::path resolved(const fs::path& path) {
  std::error_code error;
  fs::path target = write_target(path);
  const fs::path canonical = fs::weakly_canonical(fs::absolute(target), error);
  return error ? fs::absolute(target).lexically_normal() : canonical;
}

/// Whether two resolved paths are one file: the same name, or hard links of one inode.
bool same_file(const fs::path& a, const fs::path& b) {
  if (a == b) return true;
  std::error_code error;
  return fs::equivalent(a, b, error) && !error;
}

/// Whether `path` lies under the directory `tree`.
bool inside(const fs::path& path, const fs::path& tree) {
  const fs::path relative = path.lexically_relative(tree);
  return !relative.empty() && *relative.begin() != "..";
}

}  // namespace

void check_output_paths(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs) {
  // Each path resolved once: a dataset's inputs are every image it names.
  std::vector<std::pair<const NamedPath*, fs::path>> read;
  for (const NamedPath& input : inputs) {
    if (!input.path.empty()) read.emplace_back(&input, resolved(input.path));
  }
  std::vector<std::pair<const NamedPath*, fs::path>> seen;
  for (const NamedPath& output : outputs) {
    if (output.path.empty()) continue;
    const fs::path where = resolved(output.path);
    for (const auto& [other, other_where] : seen) {
      if (same_file(where, other_where)) {
        throw InputError((output.path == other->path ? output.path.string() + ": given for " + other->role + " and for " + output.role
                                                     : other->path.string() + " (" + other->role + ") and " + output.path.string() +
                                                           " (" + output.role + ") are one file") +
                         ": two outputs cannot share a file; the later would replace the earlier");
      }
    }
    for (const auto& [input, input_where] : read) {
      if (input->tree ? inside(where, input_where) || where == input_where : same_file(where, input_where)) {
        throw InputError(output.path.string() + ": " + output.role + " would be written over " + input->role +
                         (input->tree ? " (" + input->path.string() + ")" : "") +
                         ", which this run reads: choose another path");
      }
    }
    seen.emplace_back(&output, where);
  }
}

void AtomicWrites::stage(const fs::path& path, const std::string& content) {
  static std::atomic<unsigned> counter{0};
  const fs::path target = write_target(path);
  std::error_code error;
  const fs::file_status status = fs::status(target, error);
  if (fs::exists(status) && !fs::is_regular_file(status)) {
    throw FileError(path.string() + ": " +
                    (fs::is_directory(status) ? "is a directory" : "is not a regular file (a device or a pipe)") +
                    ": not replaced");
  }
  remove_stale_temporaries(target);
  const fs::path temporary = target.string() + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  const auto failure = [&](const std::string& what) {
    const std::string reason = std::strerror(errno);
    ::unlink(temporary.c_str());
    return FileError(path.string() + ": " + what + ": " + reason);
  };
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw FileError(path.string() + ": cannot create " + temporary.string() + ": " + std::strerror(errno));
  std::size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      ::close(fd);
      throw failure("cannot write");
    }
    written += std::size_t(n);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    throw failure("cannot flush to disk");
  }
  if (::close(fd) != 0) throw failure("cannot close");
  staged_.push_back({path, target, temporary});
}

void AtomicWrites::commit() {
  for (std::size_t i = 0; i < staged_.size(); ++i) {
    if (::rename(staged_[i].temporary.c_str(), staged_[i].target.c_str()) != 0) {
      const std::string reason = std::strerror(errno);
      const fs::path named = staged_[i].named;
      staged_.erase(staged_.begin(), staged_.begin() + std::ptrdiff_t(i));  // those are in place
      throw FileError(named.string() + ": cannot rename into place: " + reason);
    }
  }
  staged_.clear();
}

AtomicWrites::~AtomicWrites() {
  for (const Staged& s : staged_) ::unlink(s.temporary.c_str());
}

void write_file_atomically(const fs::path& path, const std::string& content) {
  AtomicWrites writes;
  writes.stage(path, content);
  writes.commit();
}

}  // namespace pantilt::io
