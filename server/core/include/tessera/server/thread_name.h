#pragma once
/// \file
/// Names for the daemon's threads, as `top -H`, gdb and /proc/PID/task/*/comm show them.

#include <string>
#include <thread>

namespace tessera::server {

/// Names the calling thread; the kernel keeps the first 15 bytes.
void nameThisThread(const std::string& name);
/// Names `thread` (running), as nameThisThread() does: named when this returns.
void nameThread(std::thread& thread, const std::string& name);

} // namespace tessera::server
