#pragma once
/// \file
/// What a `POST /v1/render` asks for: the query parsed, the body decoded into a display list,
/// and the job parameters that follow. Pure functions, no I/O; thread-safe.

#include "tessera/dl/display_list.h"
#include "tessera/dl/status.h"
#include "tessera/wire/job_params.h"
#include "tessera/wire/list_cache.h"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace tessera::server {

/// The query of `/v1/render?width=W&height=H&dpi=D&page=N&backend=auto|cpu|gpu`.
struct RenderQuery {
    std::optional<uint32_t> width;  ///< output pixels; the page is fitted, centred
    std::optional<uint32_t> height; ///< alone: the other side follows the page's aspect ratio
    std::optional<float> dpi;       ///< instead of a size; neither: 72 dpi
    uint32_t page = 1;              ///< 1-based page of a document (display lists have one)
    render::BackendKind backend = render::BackendKind::kAuto;
};

/// Splits a request target into its path and its (raw) query string.
struct RequestTarget {
    std::string_view path;
    std::string_view query;
};
RequestTarget splitTarget(std::string_view target);

/// Parses the query string (percent-decoded, `&`-separated). Errors: kInvalidArgument naming the
/// parameter (unknown, repeated, not a number, 0, dpi with a size, page 0, unknown backend).
[[nodiscard]] Result<RenderQuery> parseRenderQuery(std::string_view query);

/// Decodes the body by its Content-Type (parameters after `;` ignored): application/json (the
/// JSON form), application/x-tessera-display-list (the wire DisplayList payload), image/svg+xml,
/// application/pdf, or anything else sniffed (a `{` first: JSON; otherwise a document MuPDF
/// recognises). Errors: what the decoder or importer reports (kParse, kLimitExceeded,
/// kInvalidArgument, kNotFound for a page past the end, ...). With `cache`, a body decoded
/// before with the same media type and page is taken from it (no import), and a body decoded
/// here is kept there; `kept` (when given) says whether the cache holds the list returned.
[[nodiscard]] Result<dl::DisplayList> decodeRenderBody(std::string_view contentType,
                                                       std::string_view body, uint32_t page,
                                                       wire::DisplayListCache* cache = nullptr,
                                                       bool* kept = nullptr);

/// Job parameters for `query` on `list`: sizes as `tessera render --width/--height` (one side
/// alone follows the page's aspect ratio) or `--dpi`; interactive priority; `deadlineMs` as
/// given (0 = none). Errors: kInvalidArgument (an empty page with a size to fit).
[[nodiscard]] Result<wire::JobParams>
renderJobParams(const RenderQuery& query, const dl::DisplayList& list, uint32_t deadlineMs);

} // namespace tessera::server
