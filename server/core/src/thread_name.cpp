#include "tessera/server/thread_name.h"

#include <pthread.h>

namespace tessera::server {

void nameThisThread(const std::string& name) {
    // Longer names make pthread_setname_np fail with ERANGE: cut them instead.
    (void)pthread_setname_np(pthread_self(), name.substr(0, 15).c_str());
}

} // namespace tessera::server
