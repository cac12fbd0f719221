// C entry points for cancellation tokens (tp_cancel).

#include "capi/firewall.h"
#include "capi/handles.h"

using tetherplan::capi::Guard;
using tetherplan::capi::RequireNonNull;

extern "C" {

TP_API int tp_cancel_create(tp_cancel** out) {
  return Guard(__func__, [&] {
    RequireNonNull(out, "out");
    *out = nullptr;
    *out = new tp_cancel;
    return TP_OK;
  });
}

// No allocation, lock or message on the non-NULL path: this runs in signal handlers.
TP_API int tp_cancel_request(tp_cancel* cancel) {
  return Guard(__func__, [&] {
    RequireNonNull(cancel, "cancel");
    cancel->token.Request();
    return TP_OK;
  });
}

TP_API int tp_cancel_reset(tp_cancel* cancel) {
  return Guard(__func__, [&] {
    RequireNonNull(cancel, "cancel");
    cancel->token.Reset();
    return TP_OK;
  });
}

TP_API void tp_cancel_free(tp_cancel* cancel) { delete cancel; }

}  // extern "C"
