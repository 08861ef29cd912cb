#pragma once
/// \file
/// The GPU backend (paper §4–7, DESIGN: GPU backend): display lists drawn with OpenGL 4.5 core on
/// an EGL context with no window — stencil-then-cover paths, clips in the stencil's upper bits,
/// MSAA, RGB and NChannel framebuffer instances made of layers of one multisample texture array,
/// pooled and kept warm between jobs. Pixels match the CPU reference within the conformance
/// tolerances (tests/conformance/tolerances.tsv).

#include "tessera/render/renderer.h"

#include <cstdint>
#include <memory>
#include <string>

namespace tessera::gpu {

/// Which EGL device to render on.
enum class DevicePreference : uint8_t {
    kAuto = 0,     ///< a hardware device when there is one, else the surfaceless platform
    kHardware = 1, ///< a hardware device only (kUnsupported when there is none)
    kSoftware = 2, ///< Mesa's surfaceless platform (llvmpipe)
};
const char* devicePreferenceName(DevicePreference preference);
/// Parses "auto", "hardware", "software".
Result<DevicePreference> parseDevicePreference(std::string_view text);

/// What the context found on its device (capabilities(), /metrics, the log).
struct DeviceInfo {
    std::string platform;         ///< "device" or "surfaceless"
    std::string vendor, renderer; ///< GL_VENDOR, GL_RENDERER
    std::string glVersion, glslVersion;
    bool hardware = false;         ///< not a software rasterizer (llvmpipe, softpipe, …)
    bool robustness = false;       ///< reset notification (EGL_EXT_create_context_robustness)
    bool advancedBlend = false;    ///< GL_KHR_blend_equation_advanced
    bool framebufferFetch = false; ///< GL_EXT_shader_framebuffer_fetch
    uint32_t extensionCount = 0;
    uint32_t maxSamples = 0, maxColorAttachments = 0, maxDrawBuffers = 0;
    uint32_t maxTextureSize = 0, maxArrayLayers = 0;
    uint32_t programBinaryFormats = 0; ///< GL_NUM_PROGRAM_BINARY_FORMATS
};

struct GpuConfig {
    DevicePreference device = DevicePreference::kAuto;
    /// MSAA samples per pixel for antialiased renders (1 = none), clamped to the device's
    /// GL_MAX_SAMPLES (llvmpipe: 4).
    uint32_t samples = 4;
    /// Framebuffer instances of this size (pixels, square) are made at start, for RGB and for
    /// CMYK, `warmInstances` of each (the nesting of groups they serve).
    uint32_t warmTileSize = 256;
    uint32_t warmInstances = 2;
    /// Most GPU memory the framebuffer pool holds (bytes); a render that needs more than the
    /// pool can make under it fails with kOutOfMemory (and the daemon renders it on the CPU).
    uint64_t poolBudgetBytes = uint64_t(1) << 30;
    /// Directory of the program-binary cache; empty = none. Used only when the driver offers
    /// program binaries (GL_NUM_PROGRAM_BINARY_FORMATS > 0).
    std::string programCacheDir;
    /// Threads that prepare geometry (flattening, stroking) for render() and prepare().
    uint32_t prepareThreads = 1;
    /// Enable KHR_debug output into the log.
    bool debug = false;
};

/// Framebuffer-instance pool figures (paper §6.1.1).
struct PoolStats {
    uint64_t instances = 0; ///< made and kept
    uint64_t bytes = 0;     ///< GPU memory of those, estimated from their formats
    uint64_t budgetBytes = 0;
    uint64_t hits = 0;     ///< acquisitions served by a kept instance
    uint64_t misses = 0;   ///< acquisitions that made a new instance
    uint64_t refusals = 0; ///< acquisitions over the budget
};

/// The GPU backend's Renderer, for callers that need its GPU-only state (tests, metrics).
class GpuRenderer : public render::Renderer {
  public:
    virtual const DeviceInfo& deviceInfo() const = 0;
    virtual PoolStats poolStats() const = 0;
    /// A test hook: the context behaves as after a GPU reset — the next render() fails with
    /// kInternal "GPU context lost", and the one after it runs on a new context.
    virtual void simulateContextLoss() = 0;
};

/// Creates the backend on the calling thread: the EGL display and context, every shader
/// program, the warm framebuffer instances. Errors: kUnsupported (no usable EGL/GL 4.5 device,
/// with the reason), kInternal (a shader or framebuffer failed on this driver).
Result<std::unique_ptr<GpuRenderer>> createGpuRenderer(const GpuConfig& config = {});

} // namespace tessera::gpu
