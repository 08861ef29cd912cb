// tesserad: the Tessera rendering daemon. Loads the configuration, then runs a Daemon until
// SIGTERM/SIGINT. Exit status: 0 after a clean drain, 2 for a usage error, 1 for anything else.

#include "tessera/server/daemon.h"

#include <cstdio>
#include <string>
#include <vector>

namespace {

int fail(int status, const std::string& message) {
    std::fprintf(stderr, "tesserad: error: %s\n", message.c_str());
    return status;
}

} // namespace

int main(int argc, char** argv) {
    using namespace tessera;
    const std::vector<std::string> args(argv, argv + argc);
    server::DaemonConfig config;
    std::string out;
    Result<server::CommandLine> command = server::loadConfig(args, out, config);
    if (!out.empty()) std::fputs(out.c_str(), stdout);
    if (!command.isOk()) {
        const bool usage = command.status().code() == ErrorCode::kInvalidArgument;
        return fail(usage ? 2 : 1, command.status().message());
    }
    if (command->exitNow) return 0;
    if (Status valid = server::validateConfig(config); !valid.isOk()) {
        return fail(2, valid.message());
    }
    if (command->checkConfig) {
        std::fputs(server::toToml(config).c_str(), stdout);
        return 0;
    }
    if (Status logging = server::configureLogging(config.logLevel, config.logFormat);
        !logging.isOk()) {
        return fail(2, logging.message());
    }
    server::Daemon daemon(config);
    if (Status started = daemon.start(); !started.isOk()) return fail(1, started.toString());
    return daemon.run().isOk() ? 0 : 1;
}
