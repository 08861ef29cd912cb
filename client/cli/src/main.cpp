// tessera — the command-line renderer. Everything lives in tessera::cli; this is the thin main.

#include "tessera/cli/command_line.h"

#include <iostream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
    const std::vector<std::string> args(argv, argv + argc);
    return tessera::cli::runCli(args, std::cout, std::cerr);
}
