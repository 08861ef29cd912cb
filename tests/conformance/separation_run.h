#pragma once
/// \file
/// A `tessera-separations` run: for each case of separation_cases.tsv, Ghostscript's tiffsep and
/// png16m at the case's dpi into a per-run temporary folder, Tessera's CPU backend into an
/// NChannel image with exactly gs's spots in gs's order, then plane-by-plane and proof
/// comparisons, judged against the known-failure list.

#include "conformance_run.h"
#include "image_compare.h"
#include "separation_compare.h"

#include <cstdio>
#include <string>
#include <vector>

namespace tessera::conformance {

struct SeparationRunConfig {
    std::string corpusDir;
    std::string casesPath;
    std::string knownFailuresPath; ///< empty = none
    std::string workDir;           ///< the per-run temp folder is made in it (created if needed)
    std::string gsPath = "gs";
    std::string jsonPath;              ///< empty = none
    std::vector<std::string> includes; ///< globs over case ids; empty = all
    float dpi = 72;
    uint32_t jobs = 1;
    bool strict = false; ///< a listed case that passes fails the run
    bool keep = false;   ///< keep the temp folder (gs's files, Tessera's separations and proof)
    bool verbose = false;
    PlaneTarget target;
};

/// What one case gave.
struct SeparationCaseResult {
    Verdict verdict = Verdict::kFail;
    std::string reason;                     ///< one line: the failure, or the numbers of a pass
    uint32_t gsWidth = 0, gsHeight = 0;     ///< gs's separations
    uint32_t width = 0, height = 0;         ///< rasterAtDpi's
    std::vector<std::string> spots;         ///< gs's spots, in gs's order: Tessera's spot channels
    std::vector<std::string> documentSpots; ///< render::collectSpots of the page, for the report
    std::vector<std::string> warnings;      ///< what the loader did not translate
    std::vector<PlaneStats> planes;         ///< empty unless rendered
    bool proofCompared = false;
    test::DiffStats proof; ///< proofToRgb vs gs png16m, over white, threshold 32
    std::string proofNote; ///< why there is no proof comparison
    double gsMilliseconds = 0, renderMilliseconds = 0, milliseconds = 0;

    /// The plane with the largest mean |Δ| (null when none was compared).
    const PlaneStats* worstPlane() const;
};

struct SeparationCaseReport {
    SeparationCase testCase;
    SeparationCaseResult result;
    Outcome outcome = Outcome::kFailed;
    std::string listedReason;
};

struct SeparationRunReport {
    SeparationRunConfig config;
    std::vector<SeparationCaseReport> cases; ///< in case-list order
    RunSummary summary;
    std::string runDir; ///< the temp folder (removed unless config.keep)
    double seconds = 0;
};

/// Runs every case. Errors (the run cannot start): bad case list or known-failure file, an
/// include that matches no case, a known failure that names no case, gs that cannot be run, a
/// temp folder that cannot be made. Case failures are in the report.
Result<SeparationRunReport> runSeparations(const SeparationRunConfig& config);

/// One line per case ("PASS", "FAIL", "KNOWN", "UNEXPECTED-PASS"), then the summary line.
void printSeparationReport(const SeparationRunReport& report, std::FILE* out);

/// Every case's numbers as JSON. Errors: kIo.
Status writeSeparationJson(const SeparationRunReport& report, const std::string& path);

/// Parses argv[1..] of tessera-separations (see separations_main.cpp). Errors: kInvalidArgument.
Result<SeparationRunConfig> parseSeparationOptions(const std::vector<std::string>& args);
const char* separationUsage();

} // namespace tessera::conformance
