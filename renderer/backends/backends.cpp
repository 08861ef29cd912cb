#include "tessera/render/backends.h"

#include "tessera/cpu/cpu_renderer.h"

namespace tessera::render {

Result<std::unique_ptr<Renderer>> createRenderer(BackendKind kind, const RendererConfig& config) {
    switch (kind) {
    case BackendKind::kAuto:
        // No GPU backend is built yet, so auto is the CPU backend. TODO(#5): prefer a warm
        // hardware GL device when one exists.
    case BackendKind::kCpu: return cpu::createCpuRenderer(config.threads);
    case BackendKind::kNull: return createNullRenderer();
    case BackendKind::kGpu:
        return Status(ErrorCode::kUnsupported, "the gpu backend is not built yet (TODO(#5))");
    }
    return Status(ErrorCode::kInvalidArgument, "unknown backend kind");
}

} // namespace tessera::render
