// Display spaces through OpenColorIO (display_space.h): the process-wide config and transform
// cache, and the premultiplied RGBA8 conversion loop.
#include "tessera/render/display_space.h"

#include "ocio_config.h"
#include "tessera/dl/assert.h"

#include <OpenColorIO/OpenColorIO.h>
#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <new>
#include <sstream>

namespace OCIO = OCIO_NAMESPACE;

namespace tessera::render {

namespace {

/// The environment variable that names a config file to use instead of the embedded one.
constexpr const char* kConfigVariable = "TESSERA_OCIO_CONFIG";

/// Pixels converted by one OpenColorIO call (8 KiB of floats).
constexpr size_t kBatchPixels = 512;
/// log2 of the entries of apply()'s table of already converted pixels (4,096 × 8 bytes).
constexpr uint32_t kMemoBits = 12;

/// The active config and the transforms made from it, for the whole process. Every member is
/// guarded by `mutex`.
struct Registry {
    std::mutex mutex;
    bool loaded = false;
    std::string source; ///< TESSERA_OCIO_CONFIG's value when loaded; empty for the embedded one
    OCIO::ConstConfigRcPtr config;
    std::vector<std::string> names; ///< active, non-data color spaces, in config order
    std::map<std::string, std::shared_ptr<const DisplayTransform>, std::less<>> transforms;

    static Registry& instance() {
        // Never destroyed: transforms may still be applied by threads that outlive main's statics.
        static Registry* const registry = new Registry();
        return *registry;
    }

    /// Loads the config TESSERA_OCIO_CONFIG names (or the embedded one) unless it is already
    /// loaded. A failure is not remembered: the next call tries again. May throw OCIO::Exception.
    Status refresh() {
        const char* variable = std::getenv(kConfigVariable);
        std::string wanted = variable != nullptr ? variable : "";
        if (loaded && wanted == source) return Status::ok();
        loaded = false;
        config.reset();
        names.clear();
        transforms.clear();
        source = std::move(wanted);
        TESSERA_RETURN_IF_ERROR(load());
        loaded = true;
        return Status::ok();
    }

    std::string describeSource() const {
        return source.empty()
                   ? std::string("the embedded OpenColorIO config")
                   : std::string("the OpenColorIO config ") + kConfigVariable + "=" + source;
    }

    Status load() {
        if (!source.empty()) {
            std::ifstream file(source);
            if (!file)
                return {ErrorCode::kIo,
                        describeSource() + ": cannot read: " + std::strerror(errno)};
        }
        try {
            if (source.empty()) {
                std::istringstream text{std::string(detail::kEmbeddedOcioConfig)};
                config = OCIO::Config::CreateFromStream(text);
            } else {
                config = OCIO::Config::CreateFromFile(source.c_str());
            }
            config->validate();
        } catch (const OCIO::Exception& e) {
            config.reset();
            return {ErrorCode::kParse, describeSource() + ": " + e.what()};
        }
        for (int i = 0; i < config->getNumColorSpaces(); ++i) {
            const char* name = config->getColorSpaceNameByIndex(i);
            OCIO::ConstColorSpaceRcPtr space = config->getColorSpace(name);
            if (space != nullptr && !space->isData()) names.emplace_back(name);
        }
        if (std::find(names.begin(), names.end(), kRenderingSpaceName) == names.end()) {
            config.reset();
            names.clear();
            return {ErrorCode::kInvalidArgument, describeSource() + " has no color space \"" +
                                                     kRenderingSpaceName +
                                                     "\" (Tessera's rendering space)"};
        }
        return Status::ok();
    }

    std::string knownNames() const {
        std::string list;
        for (const std::string& name : names)
            list += (list.empty() ? "\"" : ", \"") + name + "\"";
        return list;
    }
};

/// 1 / a for each alpha byte a > 0 (0 for a = 0), to un-premultiply without a division.
const std::array<float, 256>& reciprocals() {
    static const std::array<float, 256> table = [] {
        std::array<float, 256> t{};
        for (size_t a = 1; a < t.size(); ++a)
            t[a] = 1.0f / float(a);
        return t;
    }();
    return table;
}

/// round(clamp(c, 0, 1) · alpha) for a converted color channel (to nearest, ties to even: the
/// default rounding mode; `+ 0.5` and truncation would round 0.49999997 up); NaN becomes 0.
inline uint8_t premultiplyRound(float c, float alpha) {
    const float clamped = c > 0.0f ? (c < 1.0f ? c : 1.0f) : 0.0f;
    return static_cast<uint8_t>(std::lrint(clamped * alpha));
}

} // namespace

struct DisplayTransform::Impl {
    OCIO::ConstCPUProcessorRcPtr processor;

    /// apply()'s scratch: the pixels waiting for OpenColorIO and a direct-mapped table from input
    /// pixel to output pixel. A key with alpha 0 is never stored, so zero marks an empty slot.
    struct Scratch {
        std::array<float, kBatchPixels * 4> batch;
        std::array<size_t, kBatchPixels> where; ///< pixel index of each batch entry
        std::array<uint32_t, size_t(1) << kMemoBits> keys{};
        std::array<uint32_t, size_t(1) << kMemoBits> values;
    };

    static uint32_t slot(uint32_t key) { return (key * 0x9E3779B1u) >> (32 - kMemoBits); }

    /// On the stack (44 KiB), so that apply() allocates nothing and cannot fail.
    void apply(uint8_t* rgba, size_t pixels) const {
        const std::array<float, 256>& inverse = reciprocals();
        Scratch storage;
        Scratch* const scratch = &storage;
        size_t queued = 0;
        for (size_t i = 0; i < pixels; ++i) {
            uint8_t* p = rgba + i * 4;
            if (p[3] == 0) continue;
            uint32_t key;
            std::memcpy(&key, p, 4);
            const uint32_t s = slot(key);
            if (scratch->keys[s] == key) {
                std::memcpy(p, &scratch->values[s], 4);
                continue;
            }
            // Un-premultiply (the conversion is defined on colors, not on color × alpha).
            float* f = &scratch->batch[queued * 4];
            const float r = inverse[p[3]];
            f[0] = float(p[0]) * r;
            f[1] = float(p[1]) * r;
            f[2] = float(p[2]) * r;
            f[3] = 1.0f;
            scratch->where[queued++] = i;
            if (queued == kBatchPixels) {
                flush(rgba, *scratch, queued);
                queued = 0;
            }
        }
        flush(rgba, *scratch, queued);
    }

    /// Converts the `queued` batch entries and writes them back re-premultiplied, remembering
    /// each input pixel's result. OpenColorIO's apply() is const and thread-safe.
    void flush(uint8_t* rgba, Scratch& scratch, size_t queued) const {
        if (queued == 0) return;
        OCIO::PackedImageDesc image(scratch.batch.data(), long(queued), 1, 4);
        processor->apply(image);
        for (size_t j = 0; j < queued; ++j) {
            uint8_t* p = rgba + scratch.where[j] * 4;
            uint32_t key;
            std::memcpy(&key, p, 4);
            const float* f = &scratch.batch[j * 4];
            const float alpha = float(p[3]);
            p[0] = premultiplyRound(f[0], alpha);
            p[1] = premultiplyRound(f[1], alpha);
            p[2] = premultiplyRound(f[2], alpha);
            const uint32_t s = slot(key);
            scratch.keys[s] = key;
            std::memcpy(&scratch.values[s], p, 4);
        }
    }
};

DisplayTransform::DisplayTransform(std::string name, std::unique_ptr<const Impl> impl)
    : mName(std::move(name)), mImpl(std::move(impl)) {}

DisplayTransform::~DisplayTransform() = default;

void DisplayTransform::apply(uint8_t* rgbaPremultiplied, size_t pixels) const {
    if (mImpl == nullptr || pixels == 0) return;
    try {
        mImpl->apply(rgbaPremultiplied, pixels);
    } catch (const std::exception&) {
        // A packed float RGBA image is what every CPU processor takes, and create() ran this
        // processor once already: a throw here is a bug, not a condition a caller can handle.
        ::tessera::detail::checkFailed(__FILE__, __LINE__,
                                       "OpenColorIO CPU processor apply() threw");
    }
}

Result<std::shared_ptr<const DisplayTransform>> DisplayTransform::create(const std::string& name) {
    Registry& registry = Registry::instance();
    try {
        std::lock_guard<std::mutex> lock(registry.mutex);
        TESSERA_RETURN_IF_ERROR(registry.refresh());
        if (auto it = registry.transforms.find(name); it != registry.transforms.end())
            return it->second;
        if (std::find(registry.names.begin(), registry.names.end(), name) == registry.names.end())
            return Status(ErrorCode::kInvalidArgument, "unknown display space \"" + name +
                                                           "\" in " + registry.describeSource() +
                                                           "; known: " + registry.knownNames());
        std::unique_ptr<const Impl> impl;
        if (name != kRenderingSpaceName) {
            // Building the processor is the slow part (milliseconds): done once per name.
            OCIO::ConstProcessorRcPtr processor =
                registry.config->getProcessor(kRenderingSpaceName, name.c_str());
            if (!processor->isNoOp()) {
                auto built = std::make_unique<Impl>();
                built->processor = processor->getOptimizedCPUProcessor(
                    OCIO::BIT_DEPTH_F32, OCIO::BIT_DEPTH_F32, OCIO::OPTIMIZATION_DEFAULT);
                // One conversion now, so that a processor that cannot run fails here as a Status
                // rather than inside apply().
                float probe[4 * 3] = {0, 0, 0, 1, 0.5f, 0.5f, 0.5f, 1, 1, 1, 1, 1};
                OCIO::PackedImageDesc probeImage(probe, 3, 1, 4);
                built->processor->apply(probeImage);
                if (!built->processor->isNoOp()) impl = std::move(built);
            }
        }
        std::shared_ptr<const DisplayTransform> transform(
            new DisplayTransform(name, std::move(impl)));
        registry.transforms.emplace(name, transform);
        return transform;
    } catch (const OCIO::Exception& e) {
        return Status(ErrorCode::kInternal, "OpenColorIO cannot convert \"" +
                                                std::string(kRenderingSpaceName) + "\" to \"" +
                                                name + "\": " + e.what());
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory,
                      "out of memory building display space \"" + name + "\"");
    } catch (const std::exception& e) {
        return Status(ErrorCode::kInternal,
                      "display space \"" + name + "\": unexpected error: " + e.what());
    }
}

std::vector<std::string> displaySpaceNames() {
    Registry& registry = Registry::instance();
    try {
        std::lock_guard<std::mutex> lock(registry.mutex);
        if (!registry.refresh().isOk()) return {};
        return registry.names;
    } catch (const OCIO::Exception&) {
        return {};
    } catch (const std::exception&) {
        return {};
    }
}

} // namespace tessera::render
