// tessera-separations: CMYK + spot separations of Tessera's CPU backend against Ghostscript's
// tiffsep, case by case (separation_cases.tsv), judged against separation_known_failures.tsv.
// Exit status: 0 when every failure is a listed known failure (and, with --strict, no listed case
// passes), 1 otherwise, 2 on bad usage or a run that could not start (e.g. gs missing).

#include "separation_run.h"

#include <cstdio>

int main(int argc, char** argv) {
    using namespace tessera::conformance;
    const std::vector<std::string> args(argv + 1, argv + argc);
    if (args.size() == 1 && (args[0] == "--help" || args[0] == "-h")) {
        std::fputs(separationUsage(), stdout);
        return 0;
    }
    auto config = parseSeparationOptions(args);
    if (!config) {
        std::fprintf(stderr, "tessera-separations: %s\n%s", config.status().toString().c_str(),
                     separationUsage());
        return 2;
    }
    auto report = runSeparations(*config);
    if (!report) {
        std::fprintf(stderr, "tessera-separations: %s\n", report.status().toString().c_str());
        return 2;
    }
    printSeparationReport(*report, stdout);
    if (!config->jsonPath.empty()) {
        const tessera::Status written = writeSeparationJson(*report, config->jsonPath);
        if (!written) {
            std::fprintf(stderr, "tessera-separations: %s\n", written.toString().c_str());
            return 2;
        }
    }
    return report->summary.failed == 0 ? 0 : 1;
}
