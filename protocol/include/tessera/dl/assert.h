#pragma once
/// \file
/// Contract checks. Never for input: input errors are Status values.
///
/// TESSERA_CHECK(cond) is always on; TESSERA_ASSERT(cond) only in debug builds. Both log
/// "file:line: check failed: cond" to stderr and abort.

namespace tessera::detail {
[[noreturn]] void checkFailed(const char* file, int line, const char* expr);
} // namespace tessera::detail

#define TESSERA_CHECK(cond)                                                                        \
    do {                                                                                           \
        if (!(cond)) ::tessera::detail::checkFailed(__FILE__, __LINE__, #cond);                    \
    } while (false)

#ifdef NDEBUG
#define TESSERA_ASSERT(cond)                                                                       \
    do {                                                                                           \
    } while (false)
#else
#define TESSERA_ASSERT(cond) TESSERA_CHECK(cond)
#endif
