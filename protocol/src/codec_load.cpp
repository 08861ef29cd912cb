// codecs() (codec/load.h): dlopen of the codec module on first use.
#include "tessera/codec/load.h"

#include <atomic>
#include <cstdlib>
#include <dlfcn.h>
#include <string>
#include <unistd.h>
#include <vector>

namespace tessera::codec {
namespace {

std::atomic<bool> gLoaded = false;

/// `<directory of /proc/self/exe>/../lib/tessera/<module>`, or "" when the link is unreadable.
[[maybe_unused]] std::string besideExecutable() {
    std::string exe(4096, '\0');
    const ssize_t n = readlink("/proc/self/exe", exe.data(), exe.size());
    if (n <= 0 || size_t(n) >= exe.size()) return {};
    exe.resize(size_t(n));
    const size_t slash = exe.rfind('/');
    if (slash == std::string::npos) return {};
    return exe.substr(0, slash) + "/../lib/tessera/" + kModuleFileName;
}

struct Loaded {
    const Codecs* codecs = nullptr;
    Status status;
};

Loaded load() {
    const std::vector<std::string> candidates = codecModuleCandidates();
    if (candidates.empty())
        return {nullptr, Status(ErrorCode::kUnsupported,
                                "encoded (PNG, JPEG, TIFF) images are not read or written by this "
                                "build (built without OpenImageIO: TESSERA_DEVICE_CHECK)")};
    std::string path = candidates.back();
    if (const char* env = std::getenv("TESSERA_CODEC_MODULE"); env != nullptr && *env != '\0')
        path = env;
    else
        for (const std::string& candidate : candidates)
            if (access(candidate.c_str(), R_OK) == 0) {
                path = candidate;
                break;
            }
    auto codecs = loadCodecModule(path);
    if (!codecs) return {nullptr, codecs.status()};
    gLoaded = true;
    return {*codecs, Status::ok()};
}

} // namespace

Result<const Codecs*> codecs() {
    static const Loaded loaded = load();
    if (loaded.codecs == nullptr) return loaded.status;
    return loaded.codecs;
}

bool codecsLoaded() { return gLoaded; }

Result<const Codecs*> loadCodecModule(const std::string& path) {
    dlerror();
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
    if (handle == nullptr) {
        const char* why = dlerror();
        return Status(ErrorCode::kInternal, "cannot load the image codec module: " +
                                                std::string(why ? why : path.c_str()));
    }
    using Entry = const Codecs* (*)(int);
    auto entry = reinterpret_cast<Entry>(dlsym(handle, kEntryPoint));
    if (entry == nullptr)
        return Status(ErrorCode::kInternal,
                      "'" + path + "' is not an image codec module (no " + kEntryPoint + ")");
    const Codecs* codecs = entry(kAbiVersion);
    if (codecs == nullptr)
        return Status(ErrorCode::kInternal, "the image codec module '" + path +
                                                "' is of another ABI version than " +
                                                std::to_string(kAbiVersion));
    return codecs;
}

std::vector<std::string> codecModuleCandidates() {
#ifdef TESSERA_CODEC_MODULE_BUILD_PATH
    std::vector<std::string> candidates;
    if (std::string beside = besideExecutable(); !beside.empty())
        candidates.push_back(std::move(beside));
    candidates.push_back(TESSERA_CODEC_MODULE_BUILD_PATH);
    return candidates;
#else
    return {};
#endif
}

} // namespace tessera::codec
