#pragma once
// Output files that appear complete or not at all.

#include <functional>
#include <ostream>
#include <string>

namespace tetherplan {

/// Calls `write` on a temporary file beside `path` (hidden: ".NAME.tmp-PID-RANDOM", mode 0666
/// less the umask), then renames it over `path`, so readers see the old file or the whole new
/// one, never a part. On any failure (including an exception from
/// `write`) the temporary file is removed and std::runtime_error names the file.
void WriteFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

}  // namespace tetherplan
