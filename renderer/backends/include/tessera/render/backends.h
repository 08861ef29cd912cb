#pragma once
/// \file
/// createRenderer(): the one place that knows every backend. The CLI, the daemon and the tests
/// pick a backend by kind through it.

#include "tessera/render/renderer.h"

#include <memory>

namespace tessera::render {

struct RendererConfig {
    /// Worker threads a CPU backend keeps warm; 0 = one per hardware thread.
    uint32_t threads = 0;
};

/// Creates a backend. kAuto picks the GPU backend when a hardware GL device is usable, else the
/// CPU backend. Errors: kUnsupported when the kind asked for is not available here (with the
/// reason), kInternal when its start-up failed.
Result<std::unique_ptr<Renderer>> createRenderer(BackendKind kind, const RendererConfig& config = {});

} // namespace tessera::render
