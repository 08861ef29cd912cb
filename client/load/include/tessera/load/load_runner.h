#pragma once
/// \file
/// The load generator: N connections submitting jobs for a while, closed or open loop.

#include "tessera/client/connection.h"
#include "tessera/load/load_options.h"
#include "tessera/load/load_report.h"

#include <string>
#include <vector>

namespace tessera::load {

/// Loads scene `path` (page 1): `.json` through the JSON text form, anything else through
/// tessera::import. Errors: kNotFound, kIo, kParse, and the validator's codes.
[[nodiscard]] Result<dl::DisplayList> loadScene(const std::string& path);

/// Runs the load described by `options` against pre-loaded `scenes` (each encoded once per
/// class). Closed loop (rate 0): each of `concurrency` connections submits back to back.
/// Open loop: arrivals at `rate` jobs/s overall (Poisson or fixed spacing), spread over the
/// connections and pipelined on them, so a slow server does not slow the arrivals.
/// Busy answers are retried after their retry-after (counted in `busy`); a lost connection is
/// reopened. Errors: the first connect's (kIo, kUnauthenticated, kProtocol), encodeJob()'s.
[[nodiscard]] Result<LoadReport> runLoad(const LoadOptions& options,
                                         const std::vector<dl::DisplayList>& scenes);

} // namespace tessera::load
