#include "capi/firewall.h"

namespace tetherplan::capi {
namespace {
thread_local std::string last_error;
}

void SetLastError(const std::string& message) { last_error = message; }

}  // namespace tetherplan::capi

extern "C" TP_API const char* tp_last_error(void) { return tetherplan::capi::last_error.c_str(); }
