#include "svg_import.h"

#include "svg_converter.h"
#include "svg_css.h"
#include "svg_parse.h"

#include <exception>
#include <new>

namespace tessera::import::svg {

Result<ImportResult> importSvg(std::span<const uint8_t> bytes, const std::string& baseDirectory,
                               const ImportOptions& options) {
    if (options.page != 0)
        return Status(ErrorCode::kNotFound, "page " + std::to_string(options.page) +
                                                " out of range: an SVG document has 1 page");
    try {
        auto document = parseDocument(bytes, options.svg);
        if (!document) return document.status();
        document->baseDirectory = baseDirectory;
        const CascadeStats stats = applyCascade(*document);
        SvgConverter converter(*document, options.svg, options.limits);
        auto result = converter.convert();
        if (result && (stats.unsupportedSelectors || stats.unsupportedAtRules)) {
            if (stats.unsupportedSelectors)
                result->warnings.push_back(
                    {"svg css: unsupported selector", stats.unsupportedSelectors});
            if (stats.unsupportedAtRules)
                result->warnings.push_back({"svg css: at-rule", stats.unsupportedAtRules});
            std::sort(result->warnings.begin(), result->warnings.end(),
                      [](const ImportWarning& a, const ImportWarning& b) {
                          return a.construct < b.construct;
                      });
        }
        return result;
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "out of memory importing SVG");
    } catch (const std::exception& e) {
        return Status(ErrorCode::kInternal, std::string("SVG import failed: ") + e.what());
    }
}

} // namespace tessera::import::svg
