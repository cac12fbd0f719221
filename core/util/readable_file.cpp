#include "core/util/readable_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <system_error>

namespace tetherplan {
namespace {

namespace fs = std::filesystem;

const char* TypeName(fs::file_type type) {
  switch (type) {
    case fs::file_type::block:
      return "a block device";
    case fs::file_type::character:
      return "a character device";
    case fs::file_type::fifo:
      return "a FIFO";
    case fs::file_type::socket:
      return "a socket";
    default:
      return "an unknown kind of file";
  }
}

std::string ErrorProblem(const std::error_code& error) {
  if (error == std::errc::too_many_symbolic_link_levels) return "is a symlink loop";
  if (error == std::errc::permission_denied) return "permission denied";
  if (error == std::errc::no_such_file_or_directory || error == std::errc::not_a_directory) {
    return "does not exist (no such file)";
  }
  return "cannot be read: " + error.message();
}

}  // namespace

std::string UnreadableFileProblem(const std::string& path) {
  if (path.empty()) return "does not exist (no such file): the path is empty";
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (status.type() == fs::file_type::not_found) {
    std::error_code link_error;
    if (fs::is_symlink(fs::symlink_status(path, link_error))) return "is a dangling symlink";
    return "does not exist (no such file)";
  }
  if (error) return ErrorProblem(error);
  if (status.type() == fs::file_type::directory) return "is a directory";
  if (status.type() != fs::file_type::regular) {
    return std::string("is not a regular file (") + TypeName(status.type()) + ")";
  }
  // A regular file: opening it cannot block, and tells whether this process may read it.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return ErrorProblem(std::error_code(errno, std::generic_category()));
  ::close(fd);
  return "";
}

}  // namespace tetherplan
