#include "tessera/server/thread_name.h"

#include <pthread.h>

namespace tessera::server {

namespace {
void name(pthread_t thread, const std::string& name) {
    // Longer names make pthread_setname_np fail with ERANGE: cut them instead.
    (void)pthread_setname_np(thread, name.substr(0, 15).c_str());
}
} // namespace

void nameThisThread(const std::string& name) { tessera::server::name(pthread_self(), name); }

void nameThread(std::thread& thread, const std::string& name) {
    tessera::server::name(thread.native_handle(), name);
}

} // namespace tessera::server
