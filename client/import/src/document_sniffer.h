#pragma once
/// \file
/// Picks a MuPDF document handler name from a document's first bytes, for inputs whose name or
/// magic string names no handler (MuPDF 1.21 chooses handlers by name only).

#include <cstdint>
#include <span>

namespace tessera::import {

/// How many leading bytes sniffDocumentType looks at.
inline constexpr size_t kSniffBytes = 4096;

/// A magic string MuPDF recognises ("pdf", "svg", "png", "xps", "epub", "cbz", ...) for the
/// content starting with `head`, or null when nothing matches. Never reads past `head`.
const char* sniffDocumentType(std::span<const uint8_t> head);

} // namespace tessera::import
