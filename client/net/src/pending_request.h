#pragma once
/// \file
/// Connection::Pending, private to the connection's translation units.

#include "tessera/client/connection.h"

#include <chrono>
#include <optional>

namespace tessera::client {

/// One request awaiting its answer; `kind` is the request's type. The reader thread writes the
/// answer fields while `done` is false; waiters read them only after seeing `done` under
/// Connection::mMutex.
struct Connection::Pending {
    uint64_t requestId = 0;
    wire::MessageType kind = wire::MessageType::kSubmitJob;
    JobHandlers handlers;
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    bool done = false;
    Status failure;                    ///< the connection failed before the answer
    JobResult result;                  ///< kSubmitJob
    std::optional<wire::Frame> answer; ///< kUploadResource / kPing: the answering frame
};

} // namespace tessera::client
