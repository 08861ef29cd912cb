// tessera-load: thin main over tessera::load.

#include "tessera/load/load_main.h"

#include <iostream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
    const std::vector<std::string> args(argv, argv + argc);
    return tessera::load::runLoadCli(args, std::cout, std::cerr);
}
