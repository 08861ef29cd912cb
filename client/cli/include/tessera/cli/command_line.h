#pragma once
/// \file
/// The `tessera` command line (CLI11), separate from main() so that tests can drive it.

#include "tessera/cli/render_request.h"

#include <iosfwd>
#include <optional>
#include <span>
#include <string>

namespace tessera::cli {

/// Exit statuses of the `tessera` executable.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1; ///< the command ran and failed
inline constexpr int kExitUsage = 2;   ///< bad command line

/// Parses `args` (args[0] is the program name). Returns the render request, or nullopt when
/// --help or --version was answered on `out`. Errors: kInvalidArgument (a usage error; the
/// message is CLI11's or validateRequest()'s). Never throws.
Result<std::optional<RenderRequest>> parseCommandLine(std::span<const std::string> args,
                                                      std::ostream& out);

/// Parses and runs. On error prints exactly one line `tessera: error: <Code>: <message>` on
/// `err` and returns kExitUsage for usage errors, kExitFailure for others. Never throws.
int runCli(std::span<const std::string> args, std::ostream& out, std::ostream& err);

} // namespace tessera::cli
