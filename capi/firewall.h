#pragma once
// The exception firewall: every C entry point runs its body through Guard(), which turns any
// C++ exception into a tp_status and a thread-local message. Nothing else may throw across.

#include "capi/tetherplan.h"
#include "core/util/cancel_token.h"

#include <cmath>
#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <string>

namespace tetherplan::capi {

/// An error with a specific C status code.
class Error : public std::runtime_error {
 public:
  Error(int status, const std::string& message) : std::runtime_error(message), status_(status) {}
  int status() const { return status_; }

 private:
  int status_;
};

/// Sets this thread's tp_last_error() message.
void SetLastError(const std::string& message);

/// Runs `body` (returning int) and converts every exception into a status code.
template <typename Body>
int Guard(const char* function, Body&& body) noexcept {
  try {
    return body();
  } catch (const Error& e) {
    SetLastError(std::string(function) + ": " + e.what());
    return e.status();
  } catch (const tetherplan::Cancelled& e) {
    SetLastError(std::string(function) + ": " + e.what());
    return TP_ERR_CANCELLED;
  } catch (const std::invalid_argument& e) {
    SetLastError(std::string(function) + ": " + e.what());
    return TP_ERR_INVALID_ARGUMENT;
  } catch (const std::bad_alloc&) {
    SetLastError(std::string(function) + ": out of memory");
    return TP_ERR_INTERNAL;
  } catch (const std::exception& e) {
    SetLastError(std::string(function) + ": internal error: " + e.what());
    return TP_ERR_INTERNAL;
  } catch (...) {
    SetLastError(std::string(function) + ": internal error: unknown exception");
    return TP_ERR_INTERNAL;
  }
}

/// Throws Error(TP_ERR_NULL_POINTER) naming `name` when `pointer` is NULL.
inline void RequireNonNull(const void* pointer, const char* name) {
  if (pointer == nullptr) throw Error(TP_ERR_NULL_POINTER, std::string(name) + " is NULL");
}

/// Throws Error(TP_ERR_INVALID_ARGUMENT) naming `name` unless all n values are finite.
inline void RequireFinite(const double* values, std::size_t n, const char* name) {
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(values[i])) {
      throw Error(TP_ERR_INVALID_ARGUMENT, std::string(name) + "[" + std::to_string(i) +
                                               "] is not finite (" + std::to_string(values[i]) +
                                               ")");
    }
  }
}

/// Throws Error(TP_ERR_VERSION) unless an options struct's `version` is one this library
/// supports, oldest to newest (a struct whose later versions append fields); `struct_name`
/// names it in the message ("tp_fly_options").
inline void RequireVersion(unsigned int version, unsigned int oldest, unsigned int newest,
                           const char* struct_name) {
  if (version < oldest || version > newest) {
    const std::string expected = oldest == newest
                                     ? std::to_string(newest)
                                     : std::to_string(oldest) + " to " + std::to_string(newest);
    throw Error(TP_ERR_VERSION, std::string(struct_name) + " version " + std::to_string(version) +
                                    " is not supported (expected " + expected + ")");
  }
}

/// RequireVersion for a struct with one version.
inline void RequireVersion(unsigned int version, unsigned int supported, const char* struct_name) {
  RequireVersion(version, supported, supported, struct_name);
}

/// Reports `needed` through `required` (if given) and throws TP_ERR_BUFFER_TOO_SMALL when the
/// capacity is short.
inline void RequireCapacity(std::size_t needed, std::size_t capacity, std::size_t* required,
                            const char* name) {
  if (required != nullptr) *required = needed;
  if (capacity < needed) {
    throw Error(TP_ERR_BUFFER_TOO_SMALL, std::string(name) + " holds " + std::to_string(capacity) +
                                             " entries, " + std::to_string(needed) + " needed");
  }
}

/// Writes `text` NUL-terminated into out[capacity] (the tp_*_problem idiom): *required (if
/// given) gets text.size() + 1; TP_ERR_BUFFER_TOO_SMALL when capacity is short. `field` names
/// the output parameter in the messages.
inline void WriteText(const std::string& text, char* out, std::size_t capacity,
                      std::size_t* required, const char* field = "text") {
  RequireCapacity(text.size() + 1, capacity, required, field);
  RequireNonNull(out, field);
  std::memcpy(out, text.c_str(), text.size() + 1);
}

}  // namespace tetherplan::capi
