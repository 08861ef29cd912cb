#include "conformance_run.h"

#include "expectation_tables.h"
#include "image_compare.h"
#include "tessera/imageio/image_io.h"
#include "tessera/render/backends.h"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>

namespace tessera::conformance {
namespace {

/// Writes <stem>.actual.png, .expected.png, .diff.png (actual and diff only when rendered).
void writeFailureImages(const std::string& outDir, const std::string& id, const CaseResult& r,
                        std::vector<std::string>& errors) {
    const std::string base = (std::filesystem::path(outDir) / caseFileStem(id)).string();
    auto write = [&](const std::string& suffix, const render::RgbaImage& image) {
        const Status s = imageio::writeImage(base + suffix, image);
        if (!s) errors.push_back(id + ": " + s.toString());
    };
    if (r.expected.width() != 0) write(".expected.png", r.expected);
    if (!r.compared) return;
    write(".actual.png", r.actual);
    write(".diff.png", test::diffImage(r.actual, r.expected, r.tolerance.maxDelta, true));
}

/// A pdfjs case: <stem>.actual.png, .expected.gs.png, .expected.mutool.png, .diff.gs.png and
/// .diff.mutool.png (ours against each; actual and diffs only when ours rendered), and for a
/// disagreement .diff.gs-mutool.png (gs against mutool).
void writeReferenceImages(const std::string& outDir, const std::string& id, const CaseResult& r,
                          std::vector<std::string>& errors) {
    const std::string base = (std::filesystem::path(outDir) / caseFileStem(id)).string();
    auto write = [&](const std::string& suffix, const render::RgbaImage& image) {
        const Status s = imageio::writeImage(base + suffix, image);
        if (!s) errors.push_back(id + ": " + s.toString());
    };
    const ReferenceComparison& ref = *r.references;
    const uint32_t threshold = r.tolerance.maxDelta;
    if (ref.gsImage.width() != 0) write(".expected.gs.png", ref.gsImage);
    if (ref.mutoolImage.width() != 0) write(".expected.mutool.png", ref.mutoolImage);
    if (ref.referencesCompared && r.verdict == Verdict::kReferencesDisagree)
        write(".diff.gs-mutool.png",
              test::diffImage(ref.gsImage, ref.mutoolImage, threshold, true));
    if (!ref.oursCompared) return;
    write(".actual.png", r.actual);
    write(".diff.gs.png", test::diffImage(r.actual, ref.gsImage, threshold, true));
    write(".diff.mutool.png", test::diffImage(r.actual, ref.mutoolImage, threshold, true));
}

/// The state worker threads share: cases to take, where results go.
struct SharedRun {
    const RunConfig& config;
    const std::vector<Tolerance>& tolerances;
    std::vector<CaseReport>& reports;
    const ReferenceRenders* referenceRenders; ///< pdfjs only
    std::atomic<size_t> next{0};
    std::mutex errorMutex;
    std::vector<std::string> imageErrors;
};

void workerLoop(SharedRun& run, std::unique_ptr<render::Renderer> renderer,
                std::unique_ptr<render::Renderer> reference, uint32_t threads) {
    CaseRunner runner(std::move(renderer), threads, std::move(reference), run.config.nchannel,
                      run.referenceRenders);
    for (size_t i = run.next++; i < run.reports.size(); i = run.next++) {
        CaseReport& report = run.reports[i];
        // Before the case, so that the last line names the culprit of a crash or a hang.
        if (run.config.verbose) std::fprintf(stderr, "RUN %s\n", report.testCase.id.c_str());
        report.result = runner.run(report.testCase, run.tolerances[i]);
        if (run.config.verbose)
            std::fprintf(stderr, "DONE %s %.1f ms\n", report.testCase.id.c_str(),
                         report.result.milliseconds);
        CaseResult& r = report.result;
        const bool judgedByReferences = r.references.has_value();
        const bool images = r.verdict == Verdict::kFail ||
                            (judgedByReferences && r.verdict == Verdict::kReferencesDisagree);
        if (!images || run.config.outDir.empty()) continue;
        std::vector<std::string> errors;
        if (judgedByReferences)
            writeReferenceImages(run.config.outDir, report.testCase.id, r, errors);
        else
            writeFailureImages(run.config.outDir, report.testCase.id, r, errors);
        r.actual = r.expected = render::RgbaImage();
        if (judgedByReferences) r.references->gsImage = r.references->mutoolImage = {};
        std::lock_guard<std::mutex> lock(run.errorMutex);
        run.imageErrors.insert(run.imageErrors.end(), errors.begin(), errors.end());
    }
}

/// One renderer per worker, created up front so that a backend that cannot start is an error
/// of the run, not of every case.
Result<std::vector<std::unique_ptr<render::Renderer>>> createRenderers(const RunConfig& config) {
    std::vector<std::unique_ptr<render::Renderer>> renderers;
    for (uint32_t i = 0; i < std::max(1u, config.jobs); ++i) {
        auto renderer = render::createRenderer(config.backend, {config.jobs > 1 ? 1u : 0u});
        if (!renderer) return renderer.status();
        renderers.push_back(std::move(*renderer));
    }
    return renderers;
}

Status prepareReports(const RunConfig& config, std::vector<CaseReport>& reports,
                      std::vector<Tolerance>& tolerances) {
    auto cases = discoverCases(config.suite, config.corpusDir, config.includes);
    if (!cases) return cases.status();
    auto table = ToleranceTable::load(config.tolerancesPath);
    if (!table) return table.status();
    for (ConformanceCase& c : *cases) {
        auto tolerance = table->lookup(c.id);
        if (!tolerance) return tolerance.status();
        tolerances.push_back(*tolerance);
        reports.push_back({std::move(c), {}, Outcome::kFailed, {}});
    }
    return Status::ok();
}

/// The pdfjs suite's reference renders. Missing tools exclude every case (so that a machine
/// without gs or mutool skips the suite instead of failing it). `temporaryCache` is set when
/// the cache is a temporary folder the caller removes.
Result<ReferenceRenders> openReferenceRenders(const RunConfig& config,
                                              std::vector<CaseReport>& reports,
                                              std::string& temporaryCache) {
    std::string cacheDir = config.referenceCacheDir;
    if (cacheDir.empty() && !config.outDir.empty())
        cacheDir = (std::filesystem::path(config.outDir) / "references").string();
    if (cacheDir.empty()) {
        std::error_code ec;
        std::string pattern =
            (std::filesystem::temp_directory_path(ec) / "tessera-references-XXXXXX").string();
        if (ec || !::mkdtemp(pattern.data()))
            return Status(ErrorCode::kIo, "cannot make a temporary reference cache");
        cacheDir = temporaryCache = pattern;
    }
    auto renders = ReferenceRenders::open(cacheDir);
    if (!renders) return renders.status();
    const std::string missing = renders->missingTools();
    if (!missing.empty())
        for (CaseReport& r : reports)
            if (r.testCase.excludedReason.empty())
                r.testCase.excludedReason = "reference renderer missing: " + missing;
    return renders;
}

} // namespace

const char* outcomeName(Outcome outcome) {
    switch (outcome) {
    case Outcome::kPassed: return "passed";
    case Outcome::kFailed: return "failed";
    case Outcome::kKnownFailure: return "known-failure";
    case Outcome::kUnexpectedPass: return "unexpected-pass";
    case Outcome::kExcluded: return "excluded";
    case Outcome::kReferencesDisagree: return "references-disagree";
    }
    return "?";
}

Outcome classify(Verdict verdict, bool listed) {
    switch (verdict) {
    case Verdict::kPass: return listed ? Outcome::kUnexpectedPass : Outcome::kPassed;
    case Verdict::kFail: return listed ? Outcome::kKnownFailure : Outcome::kFailed;
    case Verdict::kExcluded: return Outcome::kExcluded;
    case Verdict::kReferencesDisagree: return Outcome::kReferencesDisagree;
    }
    return Outcome::kFailed;
}

void countOutcome(Outcome outcome, bool strict, RunSummary& s) {
    switch (outcome) {
    case Outcome::kPassed: ++s.passed; break;
    case Outcome::kFailed: ++s.failed; break;
    case Outcome::kKnownFailure: ++s.knownFailures, ++s.skipped; break;
    case Outcome::kExcluded: ++s.excluded, ++s.skipped; break;
    case Outcome::kReferencesDisagree: ++s.referencesDisagree, ++s.skipped; break;
    case Outcome::kUnexpectedPass:
        ++s.unexpectedPasses;
        ++(strict ? s.failed : s.passed);
        break;
    }
}

Result<RunReport> runConformance(const RunConfig& config) {
    RunReport report{config, {}, {}, {}, {}, {}};
    std::vector<Tolerance> tolerances;
    TESSERA_RETURN_IF_ERROR(prepareReports(config, report.cases, tolerances));
    KnownFailures known;
    if (!config.knownFailuresPath.empty()) {
        auto loaded = KnownFailures::load(config.knownFailuresPath);
        if (!loaded) return loaded.status();
        known = std::move(*loaded);
    }
    if (!config.outDir.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(config.outDir, ec);
        if (ec)
            return Status(ErrorCode::kIo, "cannot create '" + config.outDir + "': " + ec.message());
    }
    auto renderers = createRenderers(config);
    if (!renderers) return renderers.status();
    report.backendName = (*renderers)[0]->name();
    std::vector<std::unique_ptr<render::Renderer>> references(renderers->size());
    if (config.against != render::BackendKind::kNull) {
        for (auto& r : references) {
            auto made = render::createRenderer(config.against, {1});
            if (!made) return made.status();
            r = std::move(made).value();
        }
        report.backendName += std::string(" against ") + references[0]->name();
    }

    std::optional<ReferenceRenders> referenceRenders;
    std::string temporaryCache;
    if (judgedByReferences(config.suite)) {
        auto opened = openReferenceRenders(config, report.cases, temporaryCache);
        if (!opened) return opened.status();
        referenceRenders.emplace(std::move(*opened));
        if (temporaryCache.empty()) report.referenceCacheDir = referenceRenders->cacheDir();
    }

    SharedRun shared{config, tolerances, report.cases,
                     referenceRenders ? &*referenceRenders : nullptr};
    const uint32_t threadsEach = renderers->size() > 1 ? 1 : 0;
    std::vector<std::thread> workers;
    for (size_t i = 0; i < renderers->size(); ++i)
        workers.emplace_back(workerLoop, std::ref(shared), std::move((*renderers)[i]),
                             std::move(references[i]), threadsEach);
    for (std::thread& worker : workers)
        worker.join();
    report.imageErrors = std::move(shared.imageErrors);
    if (!temporaryCache.empty()) {
        std::error_code ec;
        std::filesystem::remove_all(temporaryCache, ec);
    }

    for (CaseReport& c : report.cases) {
        const std::string* listed = known.reason(c.testCase.id);
        if (listed) c.listedReason = *listed;
        c.outcome = classify(c.result.verdict, listed != nullptr);
        countOutcome(c.outcome, config.strict, report.summary);
    }
    return report;
}

} // namespace tessera::conformance
