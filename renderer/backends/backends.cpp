#include "tessera/render/backends.h"

#include "tessera/cpu/cpu_renderer.h"

namespace tessera::render {
namespace {

Result<std::unique_ptr<Renderer>> createGpu(const RendererConfig& config,
                                            gpu::DevicePreference device) {
    gpu::GpuConfig gpuConfig = config.gpu;
    gpuConfig.device = device;
    gpuConfig.prepareThreads = std::max(1u, config.threads);
    auto made = gpu::createGpuRenderer(gpuConfig);
    if (!made) return made.status();
    return std::unique_ptr<Renderer>(std::move(made).value());
}

} // namespace

Result<std::unique_ptr<Renderer>> createRenderer(BackendKind kind, const RendererConfig& config) {
    switch (kind) {
    case BackendKind::kAuto: {
        // A hardware GL device when one starts; on a software one (llvmpipe) the CPU backend
        // is faster, so auto never picks it (DESIGN: GPU backend).
        auto gpu = createGpu(config, gpu::DevicePreference::kHardware);
        if (gpu && (*gpu)->capabilities().hardware) return gpu;
        return cpu::createCpuRenderer(config.threads);
    }
    case BackendKind::kCpu: return cpu::createCpuRenderer(config.threads);
    case BackendKind::kNull: return createNullRenderer();
    case BackendKind::kGpu: return createGpu(config, config.gpu.device);
    }
    return Status(ErrorCode::kInvalidArgument, "unknown backend kind");
}

} // namespace tessera::render
