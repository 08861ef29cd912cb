#include "tessera/server/renderer_factory.h"

namespace tessera::server {
namespace {

class BackendRendererFactory final : public RendererFactory {
  public:
    BackendRendererFactory(render::BackendKind preferred, render::RendererConfig config,
                           bool gpuOnSoftwareGl)
        : mPreferred(preferred), mCpuConfig(std::move(config)), mGpuOnSoftwareGl(gpuOnSoftwareGl) {}

    Result<WorkerRenderers> createWorkerRenderers(uint32_t) override {
        WorkerRenderers renderers;
        Result<std::unique_ptr<render::Renderer>> cpu =
            render::createRenderer(render::BackendKind::kCpu, mCpuConfig);
        if (!cpu) return cpu.status();
        renderers.cpu = std::move(cpu).value();
        renderers.preferred = createPreferred();
        return renderers;
    }

  private:
    std::unique_ptr<render::Renderer> createPreferred() const {
        if (mPreferred == render::BackendKind::kCpu) return nullptr;
        // `auto` with render.gpu_on_software_gl: the GPU backend on whatever device there is.
        const render::BackendKind kind =
            mPreferred == render::BackendKind::kAuto && mGpuOnSoftwareGl ? render::BackendKind::kGpu
                                                                         : mPreferred;
        Result<std::unique_ptr<render::Renderer>> made = render::createRenderer(kind, mCpuConfig);
        if (!made) return nullptr; // e.g. no GL device here: the worker renders on the CPU
        std::unique_ptr<render::Renderer> renderer = std::move(made).value();
        // kAuto resolves to the CPU backend when no hardware GL device is usable; the worker
        // already has one of those.
        if (renderer->kind() == render::BackendKind::kCpu) return nullptr;
        if (mPreferred == render::BackendKind::kAuto && !mGpuOnSoftwareGl &&
            !renderer->capabilities().hardware)
            return nullptr;
        return renderer;
    }

    render::BackendKind mPreferred;
    render::RendererConfig mCpuConfig;
    bool mGpuOnSoftwareGl;
};

} // namespace

std::unique_ptr<RendererFactory> createBackendRendererFactory(render::BackendKind preferred,
                                                              render::RendererConfig config,
                                                              bool gpuOnSoftwareGl) {
    return std::make_unique<BackendRendererFactory>(preferred, std::move(config), gpuOnSoftwareGl);
}

} // namespace tessera::server
