// tessera-bench — whole-scene benchmarks; the work lives in tessera::bench.

#include "tessera/bench/scene_bench.h"

#include <iostream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
    const std::vector<std::string> args(argv, argv + argc);
    return tessera::bench::runBenchCli(args, std::cout, std::cerr);
}
