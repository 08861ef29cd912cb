#include "separation_run.h"

#include "expectation_tables.h"
#include "run_report.h"
#include "subprocess.h"
#include "tessera/cli/document_loader.h"
#include "tessera/imageio/image_io.h"
#include "tessera/imageio/nchannel_io.h"
#include "tessera/render/backends.h"
#include "tessera/render/color_manager.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

namespace tessera::conformance {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double millisecondsSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

/// "pdfjs/devicen" → "pdfjs_devicen", the case's folder in the run folder.
std::string fileStem(const std::string& id) {
    std::string stem = id;
    for (char& ch : stem)
        if (ch == '/') ch = '_';
    return stem;
}

std::vector<std::string> gsArgs(const SeparationRunConfig& config, const std::string& device,
                                uint32_t page, const std::string& output,
                                const std::string& document) {
    char dpi[32];
    std::snprintf(dpi, sizeof dpi, "-r%g", double(config.dpi));
    std::vector<std::string> args = {config.gsPath,
                                     "-q",
                                     "-dNOPAUSE",
                                     "-dBATCH",
                                     "-dSAFER",
                                     "-sDEVICE=" + device,
                                     dpi,
                                     "-dFirstPage=" + std::to_string(page),
                                     "-dLastPage=" + std::to_string(page)};
    // The CropBox, as Tessera (MuPDF) renders a page, not gs's default MediaBox.
    args.push_back("-dUseCropBox");
    if (device == "tiffsep") args.push_back("-dPrintSpotCMYK"); // the spots, in gs's order
    args.push_back("-sOutputFile=" + output);
    args.push_back(document);
    return args;
}

/// Runs gs; on a non-zero exit, a failure reason naming the device and gs's last line.
Result<std::string> runGs(const SeparationRunConfig& config, const std::string& device,
                          uint32_t page, const std::string& output, const std::string& document,
                          const std::string& logPath) {
    auto rc = runProcess(gsArgs(config, device, page, output, document), logPath);
    if (!rc) return rc.status();
    const std::string log = readLog(logPath);
    if (*rc != 0)
        return Status(ErrorCode::kInternal, "gs " + device + " exited with " + std::to_string(*rc) +
                                                ": " + lastLine(log));
    return log;
}

std::string joined(const std::vector<std::string>& names) {
    std::string text;
    for (const std::string& n : names)
        text += (text.empty() ? "" : ",") + n;
    return text;
}

/// Runs one case in `caseDir` (empty, made by the caller).
class SeparationCaseRunner {
  public:
    SeparationCaseRunner(const SeparationRunConfig& config, std::unique_ptr<render::Renderer> r,
                         uint32_t threads)
        : mConfig(config), mRenderer(std::move(r)), mThreads(threads) {}

    SeparationCaseResult run(const SeparationCase& c, const std::string& caseDir) {
        const auto start = Clock::now();
        SeparationCaseResult result;
        const std::string document = (fs::path(mConfig.corpusDir) / c.document).string();
        if (!fs::exists(document)) {
            result.verdict = Verdict::kExcluded;
            result.reason = "not in this corpus copy: " + document;
        } else {
            runCase(c, document, caseDir, result);
        }
        if (result.verdict == Verdict::kFail && !result.warnings.empty())
            result.reason += "; loader dropped: " + joined(result.warnings);
        result.milliseconds = millisecondsSince(start);
        return result;
    }

  private:
    using Planes = std::map<std::string, imageio::GrayPlane>;

    void runCase(const SeparationCase& c, const std::string& document, const std::string& dir,
                 SeparationCaseResult& result) {
        Planes planes;
        if (const Status s = readGsSeparations(c, document, dir, result, planes); !s)
            return fail(result, s.message());
        auto loaded = cli::loadDocument(document, c.page);
        if (!loaded) return fail(result, "load: " + loaded.status().toString());
        for (const cli::LoadWarning& w : loaded->warnings)
            result.warnings.push_back(w.construct + "×" + std::to_string(w.count));
        const dl::DisplayList& list = loaded->list;
        result.documentSpots = render::collectSpots(list);
        std::string sizeNote;
        auto image = renderTessera(list, result, sizeNote);
        if (!image) return fail(result, image.status().message());
        if (!sizeNote.empty()) {
            // Over the common top-left area: both renderers put the page's top-left corner at
            // pixel (0, 0).
            const uint32_t w = std::min(result.width, result.gsWidth),
                           h = std::min(result.height, result.gsHeight);
            *image = cropTopLeft(*image, w, h);
            for (auto& [ink, plane] : planes)
                plane = cropTopLeft(plane, w, h);
            sizeNote += "; over the common " + std::to_string(w) + "x" + std::to_string(h);
        }
        judgePlanes(*image, planes, sizeNote, result);
        compareProof(c, document, dir, list, *image, result);
        if (mConfig.keep) keepFiles(dir, *image, planes);
    }

    /// gs tiffsep into `dir`: result's spots (gs's, in gs's order) and size, and every plane.
    Status readGsSeparations(const SeparationCase& c, const std::string& document,
                             const std::string& dir, SeparationCaseResult& result, Planes& planes) {
        const auto gsStart = Clock::now();
        auto log = runGs(mConfig, "tiffsep", c.page, dir + "/gs.tif", document, dir + "/gs.log");
        result.gsMilliseconds = millisecondsSince(gsStart);
        if (!log) return log.status();
        auto inks = listSeparationInks(dir, "gs");
        if (!inks) return {ErrorCode::kInternal, "gs output: " + inks.status().toString()};
        for (const char* process : render::kProcessInkNames)
            if (std::find(inks->begin(), inks->end(), process) == inks->end())
                return {ErrorCode::kInternal,
                        std::string("gs wrote no ") + process + " separation: " + lastLine(*log)};
        result.spots = orderSpots(*inks, spotOrderFromGsLog(*log));
        for (const std::string& ink : *inks) {
            auto plane = imageio::readGrayPlane(imageio::separationFileName(dir + "/gs", ink));
            if (!plane) return {ErrorCode::kInternal, "gs plane: " + plane.status().toString()};
            if (planes.empty()) result.gsWidth = plane->width, result.gsHeight = plane->height;
            if (plane->width != result.gsWidth || plane->height != result.gsHeight)
                return {ErrorCode::kInternal, "gs planes differ in size (" + ink + ")"};
            planes.emplace(ink, std::move(*plane));
        }
        return Status::ok();
    }

    /// Tessera at rasterAtDpi's size with exactly gs's spots. A size that differs from gs's
    /// (a page box with fractional sides: rasterAtDpi rounds it out as mutool does, gs rounds to
    /// the nearest pixel) sets `sizeNote`, and the planes are compared over the common area,
    /// which is all of gs's; by more than 2 px it is an error.
    Result<render::NChannelImage> renderTessera(const dl::DisplayList& list,
                                                SeparationCaseResult& result,
                                                std::string& sizeNote) {
        auto raster = render::rasterAtDpi(list.page(), mConfig.dpi);
        if (!raster)
            return Status(ErrorCode::kInternal, "rasterAtDpi: " + raster.status().toString());
        result.width = raster->width;
        result.height = raster->height;
        if (result.width != result.gsWidth || result.height != result.gsHeight) {
            sizeNote = "size: rasterAtDpi gives " + std::to_string(result.width) + "x" +
                       std::to_string(result.height) + ", gs wrote " +
                       std::to_string(result.gsWidth) + "x" + std::to_string(result.gsHeight);
            const auto near = [](uint32_t a, uint32_t b) { return (a > b ? a - b : b - a) <= 2; };
            if (!near(result.width, result.gsWidth) || !near(result.height, result.gsHeight))
                return Status(ErrorCode::kInternal, sizeNote);
        }
        if (result.spots.size() > render::kMaxTargetSpots)
            return Status(ErrorCode::kInternal, std::to_string(result.spots.size()) +
                                                    " gs spots exceed " +
                                                    std::to_string(render::kMaxTargetSpots));
        render::NChannelImage image(result.width, result.height, result.spots, 8);
        render::RenderOptions options;
        options.width = result.width;
        options.height = result.height;
        options.pageToDevice = raster->pageToDevice;
        options.threads = mThreads;
        const auto renderStart = Clock::now();
        const Status rendered = mRenderer->render(list, image.target(), options);
        result.renderMilliseconds = millisecondsSince(renderStart);
        if (!rendered)
            return Status(ErrorCode::kInternal, "renderer: " + rendered.toString() +
                                                    (sizeNote.empty() ? "" : "; also " + sizeNote));
        return image;
    }

    /// Every plane against the target; the verdict and the reason line.
    void judgePlanes(const render::NChannelImage& image, const Planes& planes,
                     const std::string& sizeNote, SeparationCaseResult& result) const {
        std::vector<const PlaneStats*> failing;
        for (uint32_t ch = 0; ch < image.inks(); ++ch)
            result.planes.push_back(
                comparePlane(image, ch, planes.at(image.channelName(ch)), mConfig.target));
        for (const PlaneStats& p : result.planes)
            if (!meetsTarget(p, mConfig.target)) failing.push_back(&p);
        std::sort(failing.begin(), failing.end(),
                  [](const PlaneStats* a, const PlaneStats* b) { return a->meanAbs > b->meanAbs; });
        if (failing.empty()) {
            // A size that differs by the rounding of a fractional page box is reported, not
            // judged: every pixel gs wrote was compared.
            result.verdict = Verdict::kPass;
            result.reason = "worst " + describePlane(*result.worstPlane(), mConfig.target);
        } else {
            result.verdict = Verdict::kFail;
            result.reason = std::to_string(failing.size()) + " of " +
                            std::to_string(result.planes.size()) + " planes off target: ";
            for (size_t i = 0; i < failing.size() && i < 3; ++i)
                result.reason += (i ? "; " : "") + describePlane(*failing[i], mConfig.target);
        }
        if (!sizeNote.empty()) result.reason = sizeNote + ": " + result.reason;
    }

    /// --keep: Tessera's separations as tiffsep names them (ts(INK).tif) and diff(INK).png.
    void keepFiles(const std::string& dir, const render::NChannelImage& image,
                   const Planes& planes) const {
        (void)imageio::writeSeparations(dir + "/ts", image);
        for (uint32_t ch = 0; ch < image.inks(); ++ch) {
            std::string name = imageio::separationFileName(dir + "/diff", image.channelName(ch));
            name.replace(name.size() - 4, 4, ".png");
            (void)imageio::writeImage(
                name, planeDiffImage(image, ch, planes.at(image.channelName(ch)), mConfig.target));
        }
    }

    void compareProof(const SeparationCase& c, const std::string& document, const std::string& dir,
                      const dl::DisplayList& list, const render::NChannelImage& image,
                      SeparationCaseResult& result) {
        const auto gsStart = Clock::now();
        auto log = runGs(mConfig, "png16m", c.page, dir + "/gs.png", document, dir + "/png.log");
        result.gsMilliseconds += millisecondsSince(gsStart);
        if (!log) return void(result.proofNote = log.status().message());
        auto expected = imageio::readImage(dir + "/gs.png");
        if (!expected) return void(result.proofNote = "gs png16m: " + expected.status().toString());
        auto proof = render::proofImage(list, image);
        if (!proof) return void(result.proofNote = "proofToRgb: " + proof.status().toString());
        if (mConfig.keep) (void)imageio::writeImage(dir + "/ts.png", *proof);
        const uint32_t w = std::min(expected->width(), proof->width()),
                       h = std::min(expected->height(), proof->height());
        if (w != image.width() || h != image.height())
            return void(result.proofNote = "gs png16m is " + std::to_string(expected->width()) +
                                           "x" + std::to_string(expected->height()));
        result.proof = test::compare(cropTopLeft(*proof, w, h), cropTopLeft(*expected, w, h),
                                     mConfig.target.overDelta, true);
        result.proofCompared = true;
    }

    static void fail(SeparationCaseResult& result, std::string reason) {
        result.verdict = Verdict::kFail;
        result.reason = std::move(reason);
    }

    const SeparationRunConfig& mConfig;
    std::unique_ptr<render::Renderer> mRenderer;
    uint32_t mThreads;
};

struct SharedRun {
    const SeparationRunConfig& config;
    std::vector<SeparationCaseReport>& reports;
    const std::string& runDir;
    std::atomic<size_t> next{0};
};

void workerLoop(SharedRun& run, std::unique_ptr<render::Renderer> renderer, uint32_t threads) {
    SeparationCaseRunner runner(run.config, std::move(renderer), threads);
    for (size_t i = run.next++; i < run.reports.size(); i = run.next++) {
        SeparationCaseReport& report = run.reports[i];
        const std::string& id = report.testCase.id;
        if (run.config.verbose) std::fprintf(stderr, "RUN %s\n", id.c_str());
        const std::string dir = (fs::path(run.runDir) / fileStem(id)).string();
        std::error_code ec;
        fs::create_directories(dir, ec);
        if (ec) {
            report.result.reason = "cannot create '" + dir + "': " + ec.message();
        } else {
            report.result = runner.run(report.testCase, dir);
        }
        if (!run.config.keep) fs::remove_all(dir, ec);
        if (run.config.verbose)
            std::fprintf(stderr, "DONE %s %.0f ms (gs %.0f, render %.0f)\n", id.c_str(),
                         report.result.milliseconds, report.result.gsMilliseconds,
                         report.result.renderMilliseconds);
    }
}

Status selectCases(const SeparationRunConfig& config, const KnownFailures& known,
                   const std::vector<SeparationCase>& all,
                   std::vector<SeparationCaseReport>& reports) {
    for (const std::string& pattern : config.includes)
        if (std::none_of(all.begin(), all.end(),
                         [&](const SeparationCase& c) { return globMatches(pattern, c.id); }))
            return {ErrorCode::kNotFound, "--include '" + pattern + "' matches no case"};
    for (const SeparationCase& c : all) {
        const bool included =
            config.includes.empty() ||
            std::any_of(config.includes.begin(), config.includes.end(),
                        [&](const std::string& p) { return globMatches(p, c.id); });
        if (!included) continue;
        SeparationCaseReport report{c, {}, Outcome::kFailed, {}};
        if (const std::string* reason = known.reason(c.id)) report.listedReason = *reason;
        reports.push_back(std::move(report));
    }
    return Status::ok();
}

/// Every known failure must name a case of the list, so that the list cannot go stale.
Status checkKnownFailures(const SeparationRunConfig& config,
                          const std::vector<SeparationCase>& all) {
    if (config.knownFailuresPath.empty()) return Status::ok();
    std::ifstream in(config.knownFailuresPath);
    std::string line;
    while (std::getline(in, line)) {
        const size_t start = line.find_first_not_of(" \t\r");
        if (start == std::string::npos || line[start] == '#') continue;
        const std::string id = line.substr(start, line.find_first_of(" \t\r", start) - start);
        if (std::none_of(all.begin(), all.end(),
                         [&](const SeparationCase& c) { return c.id == id; }))
            return {ErrorCode::kInvalidArgument, config.knownFailuresPath + ": '" + id +
                                                     "' is not a case of " + config.casesPath};
    }
    return Status::ok();
}

Result<std::string> makeRunDir(const std::string& workDir) {
    std::error_code ec;
    fs::create_directories(workDir, ec);
    if (ec) return Status(ErrorCode::kIo, "cannot create '" + workDir + "': " + ec.message());
    std::string pattern = (fs::path(workDir) / "run-XXXXXX").string();
    if (!::mkdtemp(pattern.data()))
        return Status(ErrorCode::kIo, "cannot make a temp folder in '" + workDir + "'");
    return pattern;
}

/// gs -v, so that a missing gs is one clear error of the run rather than one per case.
Status checkGs(const SeparationRunConfig& config, const std::string& runDir) {
    auto rc = runProcess({config.gsPath, "-v"}, runDir + "/gs-version.log");
    if (!rc) return rc.status();
    if (*rc != 0) return {ErrorCode::kUnavailable, "'" + config.gsPath + " -v' failed"};
    return Status::ok();
}

std::string caseLine(const SeparationCaseReport& c) {
    const SeparationCaseResult& r = c.result;
    std::string numbers = r.reason;
    if (r.proofCompared) {
        char proof[96];
        std::snprintf(proof, sizeof proof, "; proof mean %.2f, %.2f%% > 32", r.proof.meanAbs,
                      100.0 * r.proof.fractionOver());
        numbers += proof;
    } else if (!r.proofNote.empty()) {
        numbers += "; no proof: " + r.proofNote;
    }
    const std::string& id = c.testCase.id;
    switch (c.outcome) {
    case Outcome::kPassed: return "PASS " + id + ": " + numbers;
    case Outcome::kFailed: return "FAIL " + id + ": " + numbers;
    case Outcome::kKnownFailure:
        return "KNOWN " + id + ": " + numbers + " [listed: " + c.listedReason + "]";
    case Outcome::kUnexpectedPass:
        return "UNEXPECTED-PASS " + id + ": listed as \"" + c.listedReason + "\" but passes (" +
               numbers + ")";
    case Outcome::kExcluded:
    case Outcome::kReferencesDisagree: return "SKIP " + id + ": " + numbers; // pdfjs only
    }
    return {};
}

nlohmann::json planeJson(const PlaneStats& p, const PlaneTarget& target) {
    return {{"ink", p.ink},
            {"mean_abs", p.meanAbs},
            {"max_delta", p.maxDelta},
            {"pixels_over", p.pixelsOver},
            {"percent_over", p.percentOver()},
            {"edge_pixels", p.edgePixels},
            {"interior_mean_abs", p.interiorMeanAbs},
            {"interior_over", p.interiorOver},
            {"tessera_ink_mean", p.tesseraInk},
            {"gs_ink_mean", p.gsInk},
            {"meets_target", meetsTarget(p, target)}};
}

bool parseUint(const std::string& text, uint32_t& out) {
    auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
    return ec == std::errc() && ptr == text.data() + text.size();
}

Status usageError(const std::string& what) { return {ErrorCode::kInvalidArgument, what}; }

} // namespace

const PlaneStats* SeparationCaseResult::worstPlane() const {
    const PlaneStats* worst = nullptr;
    for (const PlaneStats& p : planes)
        if (!worst || p.meanAbs > worst->meanAbs) worst = &p;
    return worst;
}

Result<SeparationRunReport> runSeparations(const SeparationRunConfig& config) {
    const auto start = Clock::now();
    SeparationRunReport report{config, {}, {}, {}, 0};
    auto all = loadSeparationCases(config.casesPath);
    if (!all) return all.status();
    KnownFailures known;
    if (!config.knownFailuresPath.empty()) {
        auto loaded = KnownFailures::load(config.knownFailuresPath);
        if (!loaded) return loaded.status();
        known = std::move(*loaded);
        TESSERA_RETURN_IF_ERROR(checkKnownFailures(config, *all));
    }
    TESSERA_RETURN_IF_ERROR(selectCases(config, known, *all, report.cases));
    auto runDir = makeRunDir(config.workDir);
    if (!runDir) return runDir.status();
    report.runDir = *runDir;
    if (const Status gs = checkGs(config, report.runDir); !gs) {
        std::error_code ec;
        fs::remove_all(report.runDir, ec);
        return gs;
    }

    const uint32_t jobs = std::max(1u, std::min<uint32_t>(config.jobs, report.cases.size()));
    std::vector<std::unique_ptr<render::Renderer>> renderers;
    for (uint32_t i = 0; i < jobs; ++i) {
        auto renderer = render::createRenderer(render::BackendKind::kCpu, {jobs > 1 ? 1u : 0u});
        if (!renderer) return renderer.status();
        renderers.push_back(std::move(*renderer));
    }
    SharedRun shared{config, report.cases, report.runDir};
    std::vector<std::thread> workers;
    for (auto& renderer : renderers)
        workers.emplace_back(workerLoop, std::ref(shared), std::move(renderer), jobs > 1 ? 1u : 0u);
    for (std::thread& worker : workers)
        worker.join();

    for (SeparationCaseReport& c : report.cases) {
        c.outcome = classify(c.result.verdict, !c.listedReason.empty());
        countOutcome(c.outcome, config.strict, report.summary);
    }
    if (!config.keep) {
        std::error_code ec;
        fs::remove_all(report.runDir, ec);
    }
    report.seconds = millisecondsSince(start) / 1000.0;
    return report;
}

void printSeparationReport(const SeparationRunReport& report, std::FILE* out) {
    for (const SeparationCaseReport& c : report.cases)
        std::fprintf(out, "%s\n", caseLine(c).c_str());
    if (report.config.keep) std::fprintf(out, "files kept in %s\n", report.runDir.c_str());
    std::fprintf(out, "%s (%.1f s)\n", summaryLine(report.summary).c_str(), report.seconds);
}

Status writeSeparationJson(const SeparationRunReport& report, const std::string& path) {
    using nlohmann::json;
    const SeparationRunConfig& config = report.config;
    json cases = json::array();
    for (const SeparationCaseReport& c : report.cases) {
        const SeparationCaseResult& r = c.result;
        json planes = json::array();
        for (const PlaneStats& p : r.planes)
            planes.push_back(planeJson(p, config.target));
        json j = {{"id", c.testCase.id},
                  {"document", c.testCase.document},
                  {"page", c.testCase.page},
                  {"outcome", outcomeName(c.outcome)},
                  {"reason", r.reason},
                  {"gs_size", {r.gsWidth, r.gsHeight}},
                  {"size", {r.width, r.height}},
                  {"spots", r.spots},
                  {"document_spots", r.documentSpots},
                  {"loader_dropped", r.warnings},
                  {"planes", std::move(planes)},
                  {"milliseconds", r.milliseconds},
                  {"gs_milliseconds", r.gsMilliseconds},
                  {"render_milliseconds", r.renderMilliseconds}};
        if (!c.listedReason.empty()) j["listed_reason"] = c.listedReason;
        if (r.proofCompared)
            j["proof"] = {{"mean_abs", r.proof.meanAbs},
                          {"max_delta", r.proof.maxDelta},
                          {"pixels_over", r.proof.pixelsOver},
                          {"pixels", r.proof.pixels}};
        else if (!r.proofNote.empty())
            j["proof_note"] = r.proofNote;
        cases.push_back(std::move(j));
    }
    const RunSummary& s = report.summary;
    const json j = {{"corpus", config.corpusDir},
                    {"cases_file", config.casesPath},
                    {"dpi", config.dpi},
                    {"strict", config.strict},
                    {"target",
                     {{"max_mean_abs", config.target.maxMeanAbs},
                      {"over_delta", config.target.overDelta},
                      {"edge_step", config.target.edgeStep},
                      {"max_interior_over_percent", config.target.maxInteriorOverPercent}}},
                    {"seconds", report.seconds},
                    {"summary",
                     {{"passed", s.passed},
                      {"failed", s.failed},
                      {"skipped", s.skipped},
                      {"known_failures", s.knownFailures},
                      {"excluded", s.excluded},
                      {"unexpected_passes", s.unexpectedPasses},
                      {"cases", report.cases.size()}}},
                    {"cases", std::move(cases)}};
    std::ofstream out(path);
    out << j.dump(2) << "\n";
    if (!out) return {ErrorCode::kIo, "cannot write '" + path + "'"};
    return Status::ok();
}

const char* separationUsage() {
    return "usage: tessera-separations [--corpus DIR] [--cases FILE] [--known-failures FILE]\n"
           "         [--work DIR] [--gs PATH] [--include GLOB...] [--dpi N] [--jobs N]\n"
           "         [--json FILE] [--strict] [--keep] [--verbose]\n";
}

Result<SeparationRunConfig> parseSeparationOptions(const std::vector<std::string>& args) {
    SeparationRunConfig config;
    config.corpusDir = TESSERA_SEPARATIONS_DEFAULT_CORPUS;
    config.casesPath = TESSERA_SEPARATIONS_DEFAULT_CASES;
    config.knownFailuresPath = TESSERA_SEPARATIONS_DEFAULT_KNOWN_FAILURES;
    config.workDir = TESSERA_SEPARATIONS_DEFAULT_WORK;
    for (size_t i = 0; i < args.size(); ++i) {
        const std::string& flag = args[i];
        if (flag == "--strict") {
            config.strict = true;
        } else if (flag == "--keep") {
            config.keep = true;
        } else if (flag == "--verbose") {
            config.verbose = true;
        } else if (flag == "--include") {
            const size_t first = i + 1;
            while (i + 1 < args.size() && !args[i + 1].starts_with("--"))
                config.includes.push_back(args[++i]);
            if (i + 1 == first) return usageError("--include wants at least one glob");
        } else if (i + 1 < args.size()) {
            const std::string& value = args[++i];
            if (flag == "--corpus") {
                config.corpusDir = value;
            } else if (flag == "--cases") {
                config.casesPath = value;
            } else if (flag == "--known-failures") {
                config.knownFailuresPath = value;
            } else if (flag == "--work") {
                config.workDir = value;
            } else if (flag == "--gs") {
                config.gsPath = value;
            } else if (flag == "--json") {
                config.jsonPath = value;
            } else if (flag == "--jobs") {
                if (!parseUint(value, config.jobs) || config.jobs == 0 || config.jobs > 64)
                    return usageError("--jobs wants 1..64, got '" + value + "'");
            } else if (flag == "--dpi") {
                uint32_t dpi = 0;
                if (!parseUint(value, dpi) || dpi == 0 || dpi > 2400)
                    return usageError("--dpi wants 1..2400, got '" + value + "'");
                config.dpi = float(dpi);
            } else {
                return usageError("unknown option '" + flag + "'");
            }
        } else {
            return usageError("option '" + flag + "' is unknown or lacks its value");
        }
    }
    return config;
}

} // namespace tessera::conformance
