#include "systemd_notify.h"

#include <cstdint>
#include <systemd/sd-daemon.h>

namespace tessera::server {

void notifySystemd(const char* state) {
    // unset_environment = 0: the watchdog keeps reading NOTIFY_SOCKET after READY.
    (void)sd_notify(0, state);
}

std::chrono::milliseconds watchdogInterval(unsigned configuredSeconds) {
    uint64_t usec = 0;
    if (sd_watchdog_enabled(0, &usec) > 0 && usec > 0) {
        return std::chrono::milliseconds(usec / 2000);
    }
    return std::chrono::milliseconds(uint64_t(configuredSeconds) * 500);
}

} // namespace tessera::server
