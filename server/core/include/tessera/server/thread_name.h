#pragma once
/// \file
/// Names for the daemon's threads, as `top -H`, gdb and /proc/PID/task/*/comm show them.

#include <string>

namespace tessera::server {

/// Names the calling thread; the kernel keeps the first 15 bytes.
void nameThisThread(const std::string& name);

} // namespace tessera::server
