#include "tessera/dl/status.h"

#include "tessera/dl/assert.h"

#include <cstdio>
#include <cstdlib>

namespace tessera {

const char* errorCodeName(ErrorCode code) {
    switch (code) {
    case ErrorCode::kOk: return "Ok";
    case ErrorCode::kInvalidArgument: return "InvalidArgument";
    case ErrorCode::kLimitExceeded: return "LimitExceeded";
    case ErrorCode::kUnbalanced: return "Unbalanced";
    case ErrorCode::kUnsupported: return "Unsupported";
    case ErrorCode::kParse: return "Parse";
    case ErrorCode::kIo: return "Io";
    case ErrorCode::kOutOfMemory: return "OutOfMemory";
    case ErrorCode::kInternal: return "Internal";
    case ErrorCode::kCancelled: return "Cancelled";
    case ErrorCode::kNotFound: return "NotFound";
    case ErrorCode::kBusy: return "Busy";
    case ErrorCode::kDeadlineExceeded: return "DeadlineExceeded";
    case ErrorCode::kAlreadyExists: return "AlreadyExists";
    case ErrorCode::kUnavailable: return "Unavailable";
    case ErrorCode::kUnauthenticated: return "Unauthenticated";
    case ErrorCode::kProtocol: return "Protocol";
    }
    return "Unknown";
}

std::string Status::toString() const {
    if (isOk()) return "Ok";
    return std::string(errorCodeName(mCode)) + ": " + mMessage;
}

namespace detail {
void checkFailed(const char* file, int line, const char* expr) {
    std::fprintf(stderr, "%s:%d: check failed: %s\n", file, line, expr);
    std::abort();
}
} // namespace detail

} // namespace tessera
