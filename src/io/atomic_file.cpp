// Atomic file writes: the content goes to a temporary file beside the target, is flushed to
// disk, and is renamed over the target, so a reader sees the old file or the new one, never
// half of one.
#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <string>

#include "pantilt/core/error.hpp"
#include "pantilt/io/atomic_file.hpp"

namespace pantilt::io {

void write_file_atomically(const std::filesystem::path& path, const std::string& content) {
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path temporary =
      path.string() + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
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
  if (::rename(temporary.c_str(), path.c_str()) != 0) throw failure("cannot rename into place");
}

}  // namespace pantilt::io
