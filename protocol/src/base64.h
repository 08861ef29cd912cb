#pragma once
/// \file
/// Private to tessera_dl: standard base64 (RFC 4648 §4, with '=' padding) for image and ICC
/// bytes in the JSON form.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace tessera::dl::detail {

/// Encodes `bytes` with padding and no line breaks.
std::string encodeBase64(std::span<const uint8_t> bytes);

/// The number of bytes `text` decodes to, or nullopt when its length is not a multiple of 4
/// or its padding is malformed. Lets callers check limits before decoding.
std::optional<size_t> decodedBase64Size(std::string_view text);

/// Decodes strictly: only the 64 symbols and trailing padding, no whitespace. False on bad input.
bool decodeBase64(std::string_view text, std::vector<uint8_t>& out);

} // namespace tessera::dl::detail
