#pragma once
// Why a path cannot be read as an input file, in words for people.

#include <string>

namespace tetherplan {

/// "" when `path` names a regular file this process may read; otherwise what is wrong with it:
/// "does not exist (no such file)", "is a symlink loop", "is a dangling symlink", "is a
/// directory", "is not a regular file (a character device)" (also a FIFO, a socket, ...),
/// "permission denied", or "cannot be read: <system message>". Opens nothing that could block
/// (a FIFO is never opened).
std::string UnreadableFileProblem(const std::string& path);

}  // namespace tetherplan
