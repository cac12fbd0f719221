#include "core/util/cancel_token.h"

#include <string>

namespace tetherplan {

Cancelled::Cancelled(const char* where) : std::runtime_error(std::string(where) + " cancelled") {}

void ThrowIfCancelled(const CancelToken* token, const char* where) {
  if (IsCancelled(token)) throw Cancelled(where);
}

}  // namespace tetherplan
