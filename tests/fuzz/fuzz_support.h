// Shared by the libFuzzer targets (tests/fuzz/fuzz_*.cpp): the one rule for which exceptions a
// hostile input may raise, and a private directory for inputs the core reads only from files.

#ifndef TETHERPLAN_TESTS_FUZZ_FUZZ_SUPPORT_H_
#define TETHERPLAN_TESTS_FUZZ_FUZZ_SUPPORT_H_

#include "core/world/scenario.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <typeinfo>

namespace tetherplan::fuzz {

/// Runs `body`; an exception the C ABI would report as TP_ERR_INTERNAL (anything but a
/// ScenarioError, which tp_scene_load maps to TP_ERR_IO / PARSE / INVALID_ARGUMENT, or a
/// std::invalid_argument) is a finding: bad input must get a clear error, never an internal one.
/// Returns whether `body` ran to its end.
template <typename Body>
bool ExpectOnlyInputErrors(const char* what, Body&& body) {
  try {
    body();
    return true;
  } catch (const ScenarioError&) {
  } catch (const std::invalid_argument&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "FINDING: %s threw %s (TP_ERR_INTERNAL): %s\n", what, typeid(e).name(),
                 e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "FINDING: %s threw a non-std exception (TP_ERR_INTERNAL)\n", what);
    std::abort();
  }
  return false;
}

/// A directory of this process's own (under $TMPDIR or /tmp), removed at exit.
inline const std::filesystem::path& ScratchDirectory() {
  static const std::filesystem::path directory = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/tetherplan-fuzz-XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) {
      std::perror("mkdtemp");
      std::abort();
    }
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(ScratchDirectory(), ignored);
    });
    return std::filesystem::path(pattern);
  }();
  return directory;
}

/// Writes `size` bytes to `name` in ScratchDirectory() and returns its path.
inline std::string WriteScratchFile(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = (ScratchDirectory() / name).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) {
    std::perror(path.c_str());
    std::abort();
  }
  return path;
}

}  // namespace tetherplan::fuzz

#endif  // TETHERPLAN_TESTS_FUZZ_FUZZ_SUPPORT_H_
