#pragma once
/// \file
/// The whole `tessera-load` program, callable from tests.

#include <iosfwd>
#include <span>
#include <string>

namespace tessera::load {

/// Parses, loads the scenes, runs, prints the summary on `out` and writes the JSON report.
/// Errors print one line `tessera-load: error: <Code>: <message>` on `err`. Returns 0 on
/// success, 2 for usage errors, 1 otherwise. Never throws.
int runLoadCli(std::span<const std::string> args, std::ostream& out, std::ostream& err);

} // namespace tessera::load
