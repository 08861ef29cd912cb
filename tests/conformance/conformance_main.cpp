// tessera-conformance: renders a corpus suite and compares each case with its expected image.
// Exit status: 0 when every failure is a listed known failure (and, with --strict, no listed
// case passes), 1 otherwise, 2 on bad usage or a run that could not start.

#include "run_report.h"
#include "runner_options.h"

#include <cstdio>

int main(int argc, char** argv) {
    using namespace tessera::conformance;
    const std::vector<std::string> args(argv + 1, argv + argc);
    if (args.size() == 1 && (args[0] == "--help" || args[0] == "-h")) {
        std::fputs(runnerUsage(), stdout);
        return 0;
    }
    auto config = parseRunnerOptions(args);
    if (!config) {
        std::fprintf(stderr, "tessera-conformance: %s\n%s", config.status().toString().c_str(),
                     runnerUsage());
        return 2;
    }
    auto report = runConformance(*config);
    if (!report) {
        std::fprintf(stderr, "tessera-conformance: %s\n", report.status().toString().c_str());
        return 2;
    }
    printCaseLines(*report, stdout);
    std::printf("%s\n", summaryLine(report->summary).c_str());
    if (!config->jsonPath.empty()) {
        const tessera::Status written = writeJsonReport(*report, config->jsonPath);
        if (!written) {
            std::fprintf(stderr, "tessera-conformance: %s\n", written.toString().c_str());
            return 2;
        }
    }
    return report->summary.failed == 0 ? 0 : 1;
}
