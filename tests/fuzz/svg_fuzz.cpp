// libFuzzer target: SVG bytes through Tessera's SVG front end (client/import/src/svg), as
// `POST /v1/render` receives them from clients: parse, cascade, convert, validate. Any input
// must give a display list or a Status; a crash, hang, leak or sanitizer report is a bug.
// Limits are lowered so that one input stays fast.
#include "tessera/import/importer.h"

#include <cstddef>
#include <cstdint>
#include <span>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    tessera::import::ImportOptions options;
    options.svg.maxElements = 20'000;
    options.svg.maxUseExpansions = 20'000;
    options.limits.maxCommands = 200'000;
    options.limits.maxImagePixels = 1u << 20;
    (void)tessera::import::importDocumentFromMemory(std::span<const uint8_t>(data, size), "svg",
                                                    options);
    return 0;
}
