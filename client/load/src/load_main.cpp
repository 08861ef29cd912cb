#include "tessera/load/load_main.h"

#include "tessera/load/load_runner.h"

#include <fstream>
#include <ostream>

namespace tessera::load {
namespace {

Status writeReport(const std::string& path, const LoadReport& report) {
    std::ofstream file(path, std::ios::binary | std::ios::trunc);
    file << toJson(report);
    file.close();
    if (!file) return {ErrorCode::kIo, "cannot write '" + path + "'"};
    return Status::ok();
}

Status run(const LoadOptions& options, std::ostream& out) {
    std::vector<dl::DisplayList> scenes;
    for (const std::string& path : options.scenes) {
        auto scene = loadScene(path);
        if (!scene) return {scene.status().code(), path + ": " + scene.status().message()};
        scenes.push_back(std::move(scene).value());
    }
    auto report = runLoad(options, scenes);
    if (!report) return report.status();
    printSummary(*report, out);
    if (!options.jsonPath.empty()) TESSERA_RETURN_IF_ERROR(writeReport(options.jsonPath, *report));
    return Status::ok();
}

} // namespace

int runLoadCli(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
    try {
        auto parsed = parseLoadCommandLine(args, out);
        if (!parsed) {
            err << "tessera-load: error: " << parsed.status().toString() << '\n';
            return parsed.status().code() == ErrorCode::kInvalidArgument ? 2 : 1;
        }
        if (!parsed->has_value()) return 0;
        const Status status = run(**parsed, out);
        if (!status.isOk()) {
            err << "tessera-load: error: " << status.toString() << '\n';
            return 1;
        }
        return 0;
    } catch (const std::exception& e) {
        err << "tessera-load: error: Internal: " << e.what() << '\n';
        return 1;
    }
}

} // namespace tessera::load
