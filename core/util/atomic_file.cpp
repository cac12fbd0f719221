#include "core/util/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>
#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

namespace tetherplan {
namespace {

// Creates a new, uniquely named hidden file beside `path`, ".NAME.tmp-PID-RANDOM" (O_EXCL, so
// concurrent writers of the same target, in any thread or process, never share a temporary).
// The pattern is python/tetherplan/_files.py's, which removes those of dead processes.
int CreateTemporary(const std::string& path, std::string* name) {
  const std::size_t slash = path.rfind('/');
  const std::string directory = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  std::random_device entropy;
  for (int attempt = 0; attempt < 100; ++attempt) {
    char suffix[64];
    std::snprintf(suffix, sizeof suffix, ".tmp-%ld-%08x%08x", static_cast<long>(::getpid()),
                  entropy(), entropy());
    *name = directory + "." + base + suffix;
    const int fd = ::open(name->c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0 || errno != EEXIST) return fd;
  }
  return -1;
}

}  // namespace

void WriteFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  std::ostringstream content;
  write(content);
  const std::string bytes = content.str();
  std::string temporary;
  const int fd = CreateTemporary(path, &temporary);
  if (fd < 0) {
    throw std::runtime_error("writing '" + path +
                             "': cannot create a temporary file: " + std::strerror(errno));
  }
  const char* data = bytes.data();
  size_t left = bytes.size();
  bool good = true;
  while (left > 0 && good) {
    const ssize_t written = ::write(fd, data, left);
    if (written < 0 && errno == EINTR) continue;
    good = written > 0;
    if (good) {
      data += written;
      left -= static_cast<size_t>(written);
    }
  }
  const int error = good ? 0 : errno;
  good = (::close(fd) == 0) && good;
  if (!good || std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int cause = error != 0 ? error : errno;
    std::remove(temporary.c_str());
    throw std::runtime_error("writing '" + path + "': " + std::strerror(cause));
  }
}

}  // namespace tetherplan
