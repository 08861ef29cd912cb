#pragma once
/// \file
/// The `tessera-load` command line: what to send, how hard, for how long.

#include "tessera/dl/status.h"

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace tessera::load {

/// Fractions of jobs per priority class; they sum to 1.
struct ClassMix {
    double interactive = 1.0;
    double batch = 0.0;
};

/// Parses "interactive=0.8,batch=0.2" (either may be left out: the other takes the rest; the
/// given weights are normalised to sum 1). Errors: kInvalidArgument (unknown class, bad or
/// negative number, a class given twice, all zero).
[[nodiscard]] Result<ClassMix> parseMix(const std::string& text);

/// How arrivals are spaced in an open loop.
enum class Arrivals : uint8_t { kPoisson, kFixed };

struct LoadOptions {
    std::string server;              ///< unix:PATH or tcp:HOST:PORT
    std::vector<std::string> scenes; ///< display lists (.json) or documents, page 1 each
    uint32_t concurrency = 1;        ///< connections; closed loop: one job in flight each
    double durationS = 10;           ///< submission stops after this many seconds
    double rate = 0;                 ///< open loop: jobs per second overall; 0 = closed loop
    Arrivals arrivals = Arrivals::kPoisson;
    ClassMix mix;
    uint32_t width = 0, height = 0; ///< output size; 0 = the page at 72 dpi
    uint32_t tileSize = 256;
    std::string token;
    std::string jsonPath; ///< the JSON report; empty = none
};

/// Parses `args` (args[0] = program name). nullopt when --help was printed on `out`.
/// Errors: kInvalidArgument (usage). Never throws.
[[nodiscard]] Result<std::optional<LoadOptions>>
parseLoadCommandLine(std::span<const std::string> args, std::ostream& out);

} // namespace tessera::load
