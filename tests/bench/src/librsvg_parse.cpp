#include "tessera/bench/librsvg_parse.h"

#if TESSERA_BENCH_WITH_LIBRSVG
#include <librsvg/rsvg.h>
#endif

namespace tessera::bench {

Status parseWithLibrsvg(const std::string& path) {
#if TESSERA_BENCH_WITH_LIBRSVG
    GError* error = nullptr;
    RsvgHandle* handle = rsvg_handle_new_from_file(path.c_str(), &error);
    if (!handle) {
        Status status(ErrorCode::kParse,
                      std::string("librsvg: ") + (error ? error->message : "cannot load"));
        if (error) g_error_free(error);
        return status;
    }
    g_object_unref(handle);
    return Status::ok();
#else
    (void)path;
    return Status(ErrorCode::kUnsupported, "this tessera-bench was built without librsvg");
#endif
}

} // namespace tessera::bench
