#pragma once
// Cooperative cancellation: a caller-owned flag that long computations poll.

#include <atomic>
#include <stdexcept>

namespace tetherplan {

/// A request to stop, set from any thread (or a signal handler) and polled by planning, flight
/// planning and simulation. Owned by the caller, who passes a pointer (nullptr: never
/// cancelled); no global state.
class CancelToken {
 public:
  CancelToken() = default;
  CancelToken(const CancelToken&) = delete;
  CancelToken& operator=(const CancelToken&) = delete;

  /// Asks every computation polling this token to stop. Async-signal-safe and thread-safe: one
  /// store to a lock-free atomic.
  void Request() noexcept { requested_.store(true, std::memory_order_relaxed); }
  /// Clears the request, so that the token can be reused for a new computation.
  void Reset() noexcept { requested_.store(false, std::memory_order_relaxed); }
  bool requested() const noexcept { return requested_.load(std::memory_order_relaxed); }

 private:
  static_assert(std::atomic<bool>::is_always_lock_free, "Request() must be async-signal-safe");
  std::atomic<bool> requested_{false};
};

/// Thrown by a computation that stopped because its token was requested; it returns nothing.
class Cancelled : public std::runtime_error {
 public:
  explicit Cancelled(const char* where);
};

/// True when `token` is given and requested.
inline bool IsCancelled(const CancelToken* token) { return token != nullptr && token->requested(); }

/// Throws Cancelled (naming `where`, e.g. "planning") when IsCancelled(token).
void ThrowIfCancelled(const CancelToken* token, const char* where);

}  // namespace tetherplan
