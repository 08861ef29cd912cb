#pragma once
/// \file
/// The CPU reference backend: sparse-scanline analytic coverage, tiles rendered in parallel.

#include "tessera/render/renderer.h"

#include <memory>

namespace tessera::cpu {

/// Creates the CPU backend with a warm pool of `threads` threads (0 = one per hardware thread).
std::unique_ptr<render::Renderer> createCpuRenderer(uint32_t threads = 0);

} // namespace tessera::cpu
