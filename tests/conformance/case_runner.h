#pragma once
/// \file
/// Running one conformance case: import the document, render it at its expected image's size
/// (fitted, centred), compare over white, judge against the case's tolerance.

#include "case_discovery.h"
#include "expectation_tables.h"
#include "image_compare.h"
#include "tessera/import/importer.h"
#include "tessera/render/renderer.h"

#include <memory>
#include <string>
#include <vector>

namespace tessera::conformance {

enum class Verdict {
    kPass,     ///< within tolerance
    kFail,     ///< over tolerance, or the importer, renderer or image reader returned an error
    kExcluded, ///< not run: ConformanceCase::excludedReason
};

/// A construct the importer dropped (ImportResult::warnings), kept for failure reasons.
struct DroppedConstruct {
    std::string construct;
    uint32_t count = 0;
};

/// What running one case gave.
struct CaseResult {
    Verdict verdict = Verdict::kFail;
    /// Why it failed or was excluded, in one line: "import: Unsupported: shading",
    /// "max delta 255, 812 px over 24 (budget 450)", ...; for a pass, the measured numbers.
    std::string reason;
    bool compared = false; ///< stats and budget are meaningful
    test::DiffStats stats; ///< over white, threshold = tolerance.maxDelta
    Tolerance tolerance;
    uint64_t pixelBudget = 0;
    std::vector<DroppedConstruct> dropped;
    double milliseconds = 0;
    /// Kept for failures only, for the actual/expected/diff PNGs; empty otherwise.
    render::RgbaImage actual, expected;
};

/// Runs cases on one renderer. One instance per worker thread (importDocument may run
/// concurrently: each call has its own MuPDF context).
class CaseRunner {
  public:
    /// `renderThreads`: RenderOptions::threads of each render (0 = one per hardware thread).
    /// With `reference` (the CPU backend), cases compare with its renders instead of their
    /// expected images (RunConfig::against), in RGB and, with `nchannel`, in CMYK too.
    CaseRunner(std::unique_ptr<render::Renderer> renderer, uint32_t renderThreads,
               std::unique_ptr<render::Renderer> reference = nullptr, bool nchannel = false);

    CaseResult run(const ConformanceCase& c, const Tolerance& tolerance);

  private:
    /// Import + render into `result.actual`; false (with result.reason set) on an error.
    bool renderCase(const ConformanceCase& c, CaseResult& result);
    /// The case against the reference backend: result.expected is its render.
    void runAgainstReference(const ConformanceCase& c, CaseResult& result);

    std::unique_ptr<render::Renderer> mRenderer;
    std::unique_ptr<render::Renderer> mReference;
    uint32_t mRenderThreads;
    bool mNChannel = false;
};

/// "clipPath×2, linearGradient×1"; empty when nothing was dropped.
std::string describeDropped(const std::vector<DroppedConstruct>& dropped);

} // namespace tessera::conformance
