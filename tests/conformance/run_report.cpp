#include "run_report.h"

#include <fstream>
#include <nlohmann/json.hpp>

namespace tessera::conformance {
namespace {

using nlohmann::json;

std::string caseLine(const CaseReport& c) {
    const std::string& id = c.testCase.id;
    const std::string& reason = c.result.reason;
    switch (c.outcome) {
    case Outcome::kFailed: return "FAIL " + id + ": " + reason;
    case Outcome::kKnownFailure:
        return "KNOWN " + id + ": " + reason + " [listed: " + c.listedReason + "]";
    case Outcome::kUnexpectedPass:
        return "UNEXPECTED-PASS " + id + ": listed as \"" + c.listedReason + "\" but passes (" +
               reason + ")";
    case Outcome::kExcluded:
    case Outcome::kReferencesDisagree: return "SKIP " + id + ": " + reason;
    case Outcome::kPassed: break;
    }
    return {};
}

json statsJson(const test::DiffStats& stats) {
    return {{"max_delta", stats.maxDelta},
            {"mean_abs", stats.meanAbs},
            {"pixels_over", stats.pixelsOver},
            {"pixels", stats.pixels},
            {"percent_over", 100.0 * stats.fractionOver()}};
}

json renderJson(const ReferenceRender& render, uint32_t width, uint32_t height) {
    json j = {
        {"path", render.path}, {"cached", render.cached}, {"milliseconds", render.milliseconds}};
    if (!render.error.empty()) j["error"] = render.error;
    if (width != 0) j["size"] = {width, height};
    return j;
}

/// A pdfjs case's references: both renders, the pairwise numbers, whom ours matched.
json referencesJson(const ReferenceComparison& ref, const Tolerance& tolerance) {
    json j = {{"gs", renderJson(ref.gs, ref.gsWidth, ref.gsHeight)},
              {"mutool", renderJson(ref.mutool, ref.mutoolWidth, ref.mutoolHeight)}};
    if (ref.referencesCompared) {
        j["gs_vs_mutool"] = statsJson(ref.diffs.gsVsMutool);
        j["references_agree"] = agreeWithin(ref.diffs.gsVsMutool, tolerance);
        j["pixel_budget"] = tolerance.pixelBudget(ref.diffs.gsVsMutool.pixels);
    }
    if (ref.oursCompared) {
        j["ours_vs_gs"] = statsJson(ref.diffs.oursVsGs);
        j["ours_vs_mutool"] = statsJson(ref.diffs.oursVsMutool);
        j["matched"] = referenceMatchName(ref.match);
    }
    return j;
}

json caseJson(const CaseReport& c) {
    const CaseResult& r = c.result;
    json j = {{"id", c.testCase.id},
              {"outcome", outcomeName(c.outcome)},
              {"reason", r.reason},
              {"document", c.testCase.documentPath},
              {"expected", c.testCase.expectedPath},
              {"milliseconds", r.milliseconds}};
    if (!c.listedReason.empty()) j["listed_reason"] = c.listedReason;
    if (r.compared) {
        j["max_delta"] = r.stats.maxDelta;
        j["mean_abs"] = r.stats.meanAbs;
        j["pixels_over"] = r.stats.pixelsOver;
        j["pixels"] = r.stats.pixels;
        j["pixel_budget"] = r.pixelBudget;
    }
    j["tolerance"] = {{"pattern", r.tolerance.pattern}, {"max_delta", r.tolerance.maxDelta}};
    json dropped = json::array();
    for (const DroppedConstruct& d : r.dropped)
        dropped.push_back({{"construct", d.construct}, {"count", d.count}});
    j["import_dropped"] = std::move(dropped);
    if (r.references) j["references"] = referencesJson(*r.references, r.tolerance);
    return j;
}

} // namespace

void printCaseLines(const RunReport& report, std::FILE* out) {
    for (const CaseReport& c : report.cases) {
        const std::string line = caseLine(c);
        if (!line.empty()) std::fprintf(out, "%s\n", line.c_str());
    }
    for (const std::string& error : report.imageErrors)
        std::fprintf(out, "image not written: %s\n", error.c_str());
}

std::string summaryLine(const RunSummary& s) {
    return std::to_string(s.passed) + " passed, " + std::to_string(s.failed) + " failed, " +
           std::to_string(s.skipped) + " skipped";
}

Status writeJsonReport(const RunReport& report, const std::string& path) {
    const RunSummary& s = report.summary;
    json cases = json::array();
    for (const CaseReport& c : report.cases)
        cases.push_back(caseJson(c));
    json j = {{"suite", suiteName(report.config.suite)},
              {"backend", report.backendName},
              {"corpus", report.config.corpusDir},
              {"includes", report.config.includes},
              {"strict", report.config.strict},
              {"summary",
               {{"passed", s.passed},
                {"failed", s.failed},
                {"skipped", s.skipped},
                {"known_failures", s.knownFailures},
                {"excluded", s.excluded},
                {"unexpected_passes", s.unexpectedPasses},
                {"cases", report.cases.size()}}},
              {"cases", std::move(cases)}};
    // Only where the outcome exists, so that the other suites' reports stay as they were.
    if (judgedByReferences(report.config.suite)) {
        j["summary"]["references_disagree"] = s.referencesDisagree;
        j["reference_cache"] = report.referenceCacheDir;
    }
    std::ofstream out(path);
    out << j.dump(2) << "\n";
    if (!out) return {ErrorCode::kIo, "cannot write '" + path + "'"};
    return Status::ok();
}

} // namespace tessera::conformance
