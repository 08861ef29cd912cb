#pragma once
/// \file
/// RendererFactory: where the scheduler's workers get their renderers. Each worker owns a
/// preferred renderer (the GPU backend when `auto` found a warm hardware GL device; none
/// otherwise) and the CPU renderer it falls back to. The server links only the renderer seam
/// and the backends' factory, never a backend's internals.

#include "tessera/dl/status.h"
#include "tessera/render/backends.h"
#include "tessera/render/renderer.h"

#include <cstdint>
#include <memory>

namespace tessera::server {

/// The renderers one worker owns; used only on that worker's thread.
struct WorkerRenderers {
    /// Renders a job first, unless the job asks for the CPU. Null: the worker renders on the
    /// CPU only.
    std::unique_ptr<render::Renderer> preferred;
    /// The fallback and the renderer of `backend = cpu` jobs. Never null.
    std::unique_ptr<render::Renderer> cpu;
};

/// Makes the renderers of each worker.
/// Thread-safety: createWorkerRenderers() is called once per worker, on that worker's own
/// thread (GL contexts are bound to the thread that made them), possibly on several worker
/// threads at once.
class RendererFactory {
  public:
    virtual ~RendererFactory() = default;

    /// The renderers for worker `workerIndex` (0-based), warm: contexts, programs and pools
    /// built before this returns. An error fails Scheduler::start().
    [[nodiscard]] virtual Result<WorkerRenderers> createWorkerRenderers(uint32_t workerIndex) = 0;
};

/// The production factory, through render::createRenderer(). `preferred`:
/// - kAuto: the GPU backend when a hardware GL device is usable and starts (any GL device,
///   llvmpipe included, with `gpuOnSoftwareGl`), else none;
/// - kGpu: the GPU backend (also on a software GL device, e.g. llvmpipe), else none;
/// - kNull: the null backend (to measure the server without rendering);
/// - kCpu: none, the CPU renders everything.
/// A preferred backend that cannot start is not an error (its workers render on the CPU); a CPU
/// backend that cannot start is. `config` sizes each worker's CPU thread pool and configures
/// its GPU backend (device, samples, pool budget, program cache).
std::unique_ptr<RendererFactory> createBackendRendererFactory(render::BackendKind preferred,
                                                              render::RendererConfig config = {},
                                                              bool gpuOnSoftwareGl = false);

} // namespace tessera::server
