#pragma once
/// \file
/// createRenderer(): the one place that knows every backend. The CLI, the daemon and the tests
/// pick a backend by kind through it.

#include "tessera/gpu/gpu_renderer.h"
#include "tessera/render/renderer.h"

#include <memory>

namespace tessera::render {

struct RendererConfig {
    /// Worker threads a CPU backend keeps warm; 0 = one per hardware thread.
    uint32_t threads = 0;
    /// The GPU backend's device, samples, pool and program cache; its geometry preparation
    /// runs on `threads` threads (at least 1), whatever `gpu.prepareThreads` says.
    gpu::GpuConfig gpu;
};

/// Creates a backend. kAuto picks the GPU backend when a hardware GL device is usable, else the
/// CPU backend (llvmpipe is slower than the CPU backend); kGpu renders on config.gpu.device,
/// llvmpipe included. Errors: kUnsupported when the kind asked for is not available here (with the
/// reason), kInternal when its start-up failed.
Result<std::unique_ptr<Renderer>> createRenderer(BackendKind kind,
                                                 const RendererConfig& config = {});

} // namespace tessera::render
