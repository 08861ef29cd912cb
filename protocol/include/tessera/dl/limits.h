#pragma once
/// \file
/// Named limits the validator enforces. Every limit has a default and a test at limit + 1.
/// A daemon sets its own from config; the defaults suit a print job at 1200 dpi.

#include <cstdint>

namespace tessera::dl {

struct Limits {
    uint32_t maxCommands = 4'000'000;       ///< commands in all lists together
    uint32_t maxVerbs = 64'000'000;         ///< path verbs in all paths together
    uint32_t maxPoints = 64'000'000;        ///< path points in all paths together
    uint32_t maxNestingDepth = 64;          ///< open clips + groups at any point of a list
    uint32_t maxSubListDepth = 8;           ///< patterns / masks referring to sub-lists, nested
    uint32_t maxDashes = 64;                ///< entries of one dash array
    uint32_t maxImageDimension = 32768;     ///< width or height of one image, pixels
    uint64_t maxImagePixels = 256ull << 20; ///< width × height of one image
    uint64_t maxImageBytes = 1ull << 30;    ///< all image pixel bytes together
    uint32_t maxColorants = 32;             ///< components of one color space (PDF's DeviceN cap)
    uint32_t maxFunctionSamples = 1u << 20; ///< samples × outputs of one sampled function
    uint32_t maxMeshVertices = 4'000'000;   ///< mesh points of one shading
    uint32_t maxResources = 1'000'000;      ///< entries of each resource array
    uint64_t maxOutputPixels = 1ull << 30;  ///< width × height of one render (checked by renderers)
};

} // namespace tessera::dl
