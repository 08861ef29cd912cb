#pragma once
/// \file
/// One `POST /v1/render` job through the scheduler: plans the output, submits, writes each tile
/// into a whole-page image as it arrives and encodes the PNG when the job ends.

#include "tessera/server/scheduler.h"

#include <cstdint>
#include <functional>
#include <vector>

namespace tessera::server {

/// How a render ended: a PNG, or the error with the scheduler's retry hint.
struct RenderOutcome {
    Status status;
    uint32_t retryAfterMs = 0; ///< kBusy / kUnavailable: when a retry is likely to be accepted
    std::vector<uint8_t> png;  ///< ok: the PNG bytes (straight alpha, as `tessera render`)
};

/// Called exactly once per startRender(), on any thread (a scheduler thread, an encode thread,
/// or the caller's when submit() refuses). Must not throw.
using RenderDone = std::function<void(RenderOutcome&&)>;
/// Runs a task off the scheduler's workers (PNG encoding); false when it cannot (stopping).
using PostWork = std::function<bool(std::function<void()>)>;

/// Submits `list` with `params` for `session` and reports through `done`. Returns the job id
/// while the job runs (for cancel), 0 when submit() refused it (`done` was already called).
JobId startRender(Scheduler& scheduler, SessionId session, const wire::JobParams& params,
                  dl::DisplayList list, Clock::time_point receivedAt, RenderDone done,
                  PostWork postWork, ListReuse reuse = ListReuse::kThisJobOnly);

} // namespace tessera::server
