#include "case_runner.h"

#include "gpu_compare.h"
#include "tessera/imageio/image_io.h"

#include <chrono>
#include <cstdio>

namespace tessera::conformance {
namespace {

std::string formatPercent(uint64_t part, uint64_t whole) {
    char text[32];
    std::snprintf(text, sizeof text, "%.2f%%",
                  whole == 0 ? 0.0 : 100.0 * double(part) / double(whole));
    return text;
}

/// "max delta 87, 1684 px (1.87%) over 24, budget 450 px; mean 0.41/255".
std::string describeStats(const CaseResult& r) {
    char mean[32];
    std::snprintf(mean, sizeof mean, "%.2f", r.stats.meanAbs);
    return "max delta " + std::to_string(r.stats.maxDelta) + ", " +
           std::to_string(r.stats.pixelsOver) + " px (" +
           formatPercent(r.stats.pixelsOver, r.stats.pixels) + ") over " +
           std::to_string(r.tolerance.maxDelta) + ", budget " + std::to_string(r.pixelBudget) +
           " px; mean " + mean + "/255";
}

bool withinTolerance(const CaseResult& r) {
    return r.stats.maxDelta <= r.tolerance.maxDelta || r.stats.pixelsOver <= r.pixelBudget;
}

} // namespace

std::string describeDropped(const std::vector<DroppedConstruct>& dropped) {
    std::string text;
    for (const DroppedConstruct& d : dropped) {
        if (!text.empty()) text += ", ";
        text += d.construct + "×" + std::to_string(d.count);
    }
    return text;
}

CaseRunner::CaseRunner(std::unique_ptr<render::Renderer> renderer, uint32_t renderThreads,
                       std::unique_ptr<render::Renderer> reference)
    : mRenderer(std::move(renderer)), mReference(std::move(reference)),
      mRenderThreads(renderThreads) {}

namespace {

render::RenderOptions caseOptions(const dl::DisplayList& list, uint32_t width, uint32_t height,
                                  uint32_t threads) {
    render::RenderOptions options;
    options.width = width;
    options.height = height;
    options.pageToDevice = render::fitPageTransform(list.page(), width, height);
    options.threads = threads;
    return options;
}

} // namespace

bool CaseRunner::renderCase(const ConformanceCase& c, CaseResult& result) {
    Result<import::ImportResult> imported = import::importDocument(c.documentPath, {});
    if (!imported) {
        result.reason = "import: " + imported.status().toString();
        return false;
    }
    for (const auto& w : imported->warnings)
        result.dropped.push_back({w.construct, w.count});
    const uint32_t width = result.expected.width(), height = result.expected.height();
    const render::RenderOptions options =
        caseOptions(imported->list, width, height, mRenderThreads);
    result.actual = render::RgbaImage(width, height);
    const Status rendered = mRenderer->render(imported->list, result.actual.target(), options);
    if (!rendered) {
        result.reason = std::string("renderer: ") + rendered.toString();
        return false;
    }
    return true;
}

void CaseRunner::runAgainstReference(const ConformanceCase& c, CaseResult& result) {
    // The expected image gives only the size, as in the normal run.
    Result<import::ImportResult> imported = import::importDocument(c.documentPath, {});
    if (!imported) {
        result.verdict = Verdict::kExcluded;
        result.reason = "import: " + imported.status().toString();
        return;
    }
    const dl::DisplayList& list = imported->list;
    const uint32_t width = result.expected.width(), height = result.expected.height();
    render::RenderOptions options = caseOptions(list, width, height, mRenderThreads);
    result.actual = render::RgbaImage(width, height);
    if (const Status s = mRenderer->render(list, result.actual.target(), options); !s) {
        // A construct the backend does not draw yet is not a difference from the reference.
        result.verdict = s.code() == ErrorCode::kUnsupported ? Verdict::kExcluded : Verdict::kFail;
        result.reason = std::string(mRenderer->name()) + ": " + s.toString();
        return;
    }
    render::RgbaImage reference(width, height);
    if (const Status s = mReference->render(list, reference.target(), options); !s) {
        result.verdict = Verdict::kExcluded;
        result.reason = std::string("reference ") + mReference->name() + ": " + s.toString();
        return;
    }
    // Edge probes: aliased, and aliased with the page shifted half a pixel four ways.
    std::vector<render::RgbaImage> probes;
    std::vector<const uint8_t*> probePixels;
    const float shifts[5][2] = {{0, 0}, {-0.5f, -0.5f}, {0.5f, -0.5f}, {-0.5f, 0.5f}, {0.5f, 0.5f}};
    for (const auto& shift : shifts) {
        render::RenderOptions probe = options;
        probe.antialias = false;
        probe.pageToDevice = options.pageToDevice.then(dl::Affine{1, 0, 0, 1, shift[0], shift[1]});
        probes.emplace_back(width, height);
        if (const Status s = mReference->render(list, probes.back().target(), probe); !s) {
            result.verdict = Verdict::kExcluded;
            result.reason = std::string("reference ") + mReference->name() + ": " + s.toString();
            return;
        }
        probePixels.push_back(probes.back().data());
    }
    const testing::GpuCpuDiff d =
        testing::compareGpuCpu(result.actual.data(), reference.data(), probePixels, width, height,
                               4, 1, result.tolerance.maxDelta);
    result.expected = std::move(reference);
    result.compared = true;
    result.stats.pixels = d.pixels;
    result.stats.pixelsOver = d.over;
    result.stats.maxDelta = d.maxDelta;
    result.pixelBudget = result.tolerance.pixelBudget(d.pixels);
    result.verdict = withinTolerance(result) ? Verdict::kPass : Verdict::kFail;
    result.reason =
        describeStats(result) + "; " + std::to_string(d.edgePixels) + " edge px not compared";
}

CaseResult CaseRunner::run(const ConformanceCase& c, const Tolerance& tolerance) {
    const auto start = std::chrono::steady_clock::now();
    CaseResult result;
    result.tolerance = tolerance;
    if (!c.excludedReason.empty()) {
        result.verdict = Verdict::kExcluded;
        result.reason = c.excludedReason;
        return result;
    }
    auto expected = imageio::readImage(c.expectedPath);
    if (!expected) {
        result.reason = "expected image: " + expected.status().toString();
        return result;
    }
    result.expected = std::move(*expected);
    if (mReference) {
        runAgainstReference(c, result);
    } else if (renderCase(c, result)) {
        result.compared = true;
        result.stats = test::compare(result.actual, result.expected, tolerance.maxDelta, true);
        result.pixelBudget = tolerance.pixelBudget(result.stats.pixels);
        result.verdict = withinTolerance(result) ? Verdict::kPass : Verdict::kFail;
        result.reason = describeStats(result);
    }
    if (result.verdict == Verdict::kFail && !result.dropped.empty())
        result.reason += "; import dropped: " + describeDropped(result.dropped);
    if (result.verdict == Verdict::kPass) result.actual = result.expected = render::RgbaImage();
    result.milliseconds =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return result;
}

} // namespace tessera::conformance
