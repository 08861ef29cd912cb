#include "document_sniffer.h"

#include <algorithm>
#include <string_view>

namespace tessera::import {
namespace {

std::string_view asText(std::span<const uint8_t> bytes) {
    return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

bool startsWith(std::span<const uint8_t> bytes, std::string_view prefix) {
    return asText(bytes).substr(0, prefix.size()) == prefix;
}

/// Zip containers: EPUB stores an uncompressed "mimetype" entry first (OCF §4.3), XPS names its
/// parts; anything else MuPDF opens as a comic book archive.
const char* sniffZip(std::string_view text) {
    if (text.find("application/epub+zip") != std::string_view::npos) return "epub";
    if (text.find("[Content_Types].xml") != std::string_view::npos ||
        text.find("FixedDocumentSequence") != std::string_view::npos ||
        text.find("_rels/.rels") != std::string_view::npos)
        return "xps";
    return "cbz";
}

const char* sniffMarkup(std::string_view text) {
    if (text.find("<svg") != std::string_view::npos) return "svg";
    if (text.find("<FixedPage") != std::string_view::npos) return "xps";
    if (text.find("<html") != std::string_view::npos || text.find("<HTML") != std::string_view::npos)
        return "html";
    return nullptr;
}

} // namespace

const char* sniffDocumentType(std::span<const uint8_t> head) {
    head = head.first(std::min(head.size(), kSniffBytes));
    const std::string_view text = asText(head);
    // PDF allows junk before the header; readers accept it within the first 1024 bytes.
    if (text.substr(0, 1024).find("%PDF-") != std::string_view::npos) return "pdf";
    if (startsWith(head, "\x89PNG\r\n\x1a\n")) return "png";
    if (startsWith(head, "\xFF\xD8\xFF")) return "jpg";
    if (startsWith(head, "GIF87a") || startsWith(head, "GIF89a")) return "gif";
    if (startsWith(head, std::string_view("II*\0", 4)) || startsWith(head, std::string_view("MM\0*", 4)))
        return "tif";
    if (startsWith(head, "BM")) return "bmp";
    if (startsWith(head, std::string_view("\0\0\0\x0CjP  ", 8)) ||
        startsWith(head, "\xFF\x4F\xFF\x51"))
        return "jp2";
    if (startsWith(head, "PK\x03\x04")) return sniffZip(text);
    return sniffMarkup(text);
}

} // namespace tessera::import
