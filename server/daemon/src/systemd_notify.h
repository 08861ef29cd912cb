#pragma once
/// \file
/// The systemd notify protocol (sd_notify(3)): READY, STOPPING, WATCHDOG. Every call is a no-op
/// when the process was not started by systemd (no NOTIFY_SOCKET).

#include <chrono>

namespace tessera::server {

/// Sends `state` ("READY=1", "STOPPING=1", "WATCHDOG=1"). Thread-safe.
void notifySystemd(const char* state);

/// The watchdog ping interval: half of WATCHDOG_USEC when systemd set one, else half of
/// `configuredSeconds`; zero when neither asks for pings.
std::chrono::milliseconds watchdogInterval(unsigned configuredSeconds);

} // namespace tessera::server
