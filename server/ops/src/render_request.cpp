#include "render_request.h"

#include "tessera/dl/json.h"
#include "tessera/import/importer.h"
#include "tessera/wire/submit_job.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <span>

namespace tessera::server {
namespace {

Status badQuery(std::string message) { return {ErrorCode::kInvalidArgument, std::move(message)}; }

int hexValue(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/// Percent-decodes a query component (`+` is a space, as in HTML forms). Nullopt on a bad escape.
std::optional<std::string> percentDecode(std::string_view text) {
    std::string out;
    for (size_t i = 0; i < text.size(); ++i) {
        if (text[i] == '+') {
            out += ' ';
        } else if (text[i] != '%') {
            out += text[i];
        } else {
            if (i + 2 >= text.size()) return std::nullopt;
            const int hi = hexValue(text[i + 1]), lo = hexValue(text[i + 2]);
            if (hi < 0 || lo < 0) return std::nullopt;
            out += char(hi * 16 + lo);
            i += 2;
        }
    }
    return out;
}

Result<uint32_t> parsePositive(const std::string& name, const std::string& value) {
    uint32_t parsed = 0;
    const char* end = value.data() + value.size();
    const auto [ptr, ec] = std::from_chars(value.data(), end, parsed);
    if (ec != std::errc() || ptr != end || parsed == 0)
        return badQuery("query parameter '" + name + "' must be an integer from 1 to 2^32-1");
    return parsed;
}

Result<float> parseDpi(const std::string& value) {
    float parsed = 0;
    const char* end = value.data() + value.size();
    const auto [ptr, ec] = std::from_chars(value.data(), end, parsed);
    if (ec != std::errc() || ptr != end || !(parsed > 0.0f) || !std::isfinite(parsed))
        return badQuery("query parameter 'dpi' must be a positive number");
    return parsed;
}

Result<render::BackendKind> parseBackend(const std::string& value) {
    if (value == "auto") return render::BackendKind::kAuto;
    if (value == "cpu") return render::BackendKind::kCpu;
    if (value == "gpu") return render::BackendKind::kGpu;
    return badQuery("query parameter 'backend' must be auto, cpu or gpu");
}

/// Applies one `name=value` pair to `query`; `seen` guards against repeats.
Status applyParameter(const std::string& name, const std::string& value, RenderQuery& query,
                      std::vector<std::string>& seen) {
    if (std::find(seen.begin(), seen.end(), name) != seen.end())
        return badQuery("query parameter '" + name + "' is given twice");
    seen.push_back(name);
    if (name == "width" || name == "height" || name == "page") {
        auto parsed = parsePositive(name, value);
        if (!parsed) return parsed.status();
        if (name == "width")
            query.width = *parsed;
        else if (name == "height")
            query.height = *parsed;
        else
            query.page = *parsed;
    } else if (name == "dpi") {
        auto parsed = parseDpi(value);
        if (!parsed) return parsed.status();
        query.dpi = *parsed;
    } else if (name == "backend") {
        auto parsed = parseBackend(value);
        if (!parsed) return parsed.status();
        query.backend = *parsed;
    } else {
        return badQuery("unknown query parameter '" + name + "'");
    }
    return Status::ok();
}

/// The media type of a Content-Type value: before any `;`, trimmed, lower case.
std::string mediaType(std::string_view contentType) {
    std::string type(contentType.substr(0, contentType.find(';')));
    type.erase(std::remove(type.begin(), type.end(), ' '), type.end());
    std::transform(type.begin(), type.end(), type.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return type;
}

bool looksLikeJson(std::string_view body) {
    const size_t first = body.find_first_not_of(" \t\r\n");
    return first != std::string_view::npos && body[first] == '{';
}

Status onlyPageOne(uint32_t page) {
    if (page == 1) return Status::ok();
    return {ErrorCode::kNotFound,
            "a display list has one page; page " + std::to_string(page) + " does not exist"};
}

} // namespace

RequestTarget splitTarget(std::string_view target) {
    const size_t mark = target.find('?');
    if (mark == std::string_view::npos) return {target, {}};
    return {target.substr(0, mark), target.substr(mark + 1)};
}

Result<RenderQuery> parseRenderQuery(std::string_view query) {
    RenderQuery parsed;
    std::vector<std::string> seen;
    while (!query.empty()) {
        const size_t amp = query.find('&');
        const std::string_view pair = query.substr(0, amp);
        query = amp == std::string_view::npos ? std::string_view() : query.substr(amp + 1);
        if (pair.empty()) continue;
        const size_t eq = pair.find('=');
        auto name = percentDecode(pair.substr(0, eq));
        auto value = percentDecode(eq == std::string_view::npos ? "" : pair.substr(eq + 1));
        if (!name || !value) return badQuery("bad percent escape in the query");
        TESSERA_RETURN_IF_ERROR(applyParameter(*name, *value, parsed, seen));
    }
    if (parsed.dpi && (parsed.width || parsed.height))
        return badQuery("query parameter 'dpi' cannot be combined with 'width' or 'height'");
    return parsed;
}

namespace {

/// decodeRenderBody() without the cache.
Result<dl::DisplayList> decodeBody(const std::string& type, std::string_view body,
                                   std::span<const uint8_t> bytes, uint32_t page) {
    const bool known = type == "image/svg+xml" || type == "application/pdf";
    if (type == "application/json" ||
        (!known && type != "application/x-tessera-display-list" && looksLikeJson(body))) {
        TESSERA_RETURN_IF_ERROR(onlyPageOne(page));
        return dl::readJson(body);
    }
    if (type == "application/x-tessera-display-list") {
        TESSERA_RETURN_IF_ERROR(onlyPageOne(page));
        return wire::decodeDisplayList(bytes);
    }
    import::ImportOptions options;
    options.page = page - 1;
    // An unknown type names no MuPDF handler, and then the content decides.
    auto imported = import::importDocumentFromMemory(bytes, known ? type : std::string(), options);
    if (!imported) return imported.status();
    return std::move(imported->list);
}

} // namespace

Result<dl::DisplayList> decodeRenderBody(std::string_view contentType, std::string_view body,
                                         uint32_t page, wire::DisplayListCache* cache, bool* kept) {
    if (kept != nullptr) *kept = false;
    if (body.empty()) return Status(ErrorCode::kInvalidArgument, "the request body is empty");
    const std::string type = mediaType(contentType);
    const std::span<const uint8_t> bytes(reinterpret_cast<const uint8_t*>(body.data()),
                                         body.size());
    // The media type picks the decoder and the page what it takes: both are part of the key.
    const std::string context = type + '#' + std::to_string(page);
    if (cache != nullptr) {
        if (std::optional<dl::DisplayList> found = cache->find(bytes, {}, context)) {
            if (kept != nullptr) *kept = true;
            return *found;
        }
    }
    Result<dl::DisplayList> list = decodeBody(type, body, bytes, page);
    if (list.isOk() && cache != nullptr) {
        const bool held = cache->insert(bytes, {}, *list, context);
        if (kept != nullptr) *kept = held;
    }
    return list;
}

Result<wire::JobParams> renderJobParams(const RenderQuery& query, const dl::DisplayList& list,
                                        uint32_t deadlineMs) {
    wire::JobParams params;
    params.backend = query.backend;
    params.priority = wire::PriorityClass::kInteractive;
    params.deadlineMs = deadlineMs;
    if (query.width || query.height) {
        const dl::Rect& page = list.page();
        if (page.isEmpty()) return badQuery("the page is empty: nothing to fit");
        params.width = query.width
                           ? *query.width
                           : render::sideKeepingAspect(*query.height, page.height(), page.width());
        params.height = query.height
                            ? *query.height
                            : render::sideKeepingAspect(*query.width, page.width(), page.height());
    } else {
        params.dpi = query.dpi ? *query.dpi : 72.0f;
    }
    return params;
}

} // namespace tessera::server
