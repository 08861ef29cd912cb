#include "tessera/cli/document_loader.h"

#include "tessera/dl/json.h"
#include "tessera/import/importer.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

namespace tessera::cli {
namespace {

namespace fs = std::filesystem;

Result<std::string> readTextFile(const std::string& path) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec))
        return Status(ErrorCode::kNotFound, "no such file '" + path + "'");
    std::ifstream in(path, std::ios::binary);
    if (!in) return Status(ErrorCode::kIo, "cannot open '" + path + "'");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) return Status(ErrorCode::kIo, "cannot read '" + path + "'");
    return text.str();
}

Result<LoadedDocument> loadJson(const std::string& path, uint32_t page, const dl::Limits& limits) {
    if (page != 1)
        return Status(ErrorCode::kNotFound, "page " + std::to_string(page) + " of '" + path +
                                                "': a JSON display list has one page");
    auto text = readTextFile(path);
    if (!text) return text.status();
    auto list = dl::readJson(*text, limits);
    if (!list) return Status(list.status().code(), path + ": " + list.status().message());
    return LoadedDocument{std::move(list).value(), {}, 1};
}

Result<LoadedDocument> loadThroughImporter(const std::string& path, uint32_t page,
                                           const dl::Limits& limits) {
    std::error_code ec;
    if (!fs::exists(path, ec)) return Status(ErrorCode::kNotFound, "no such file '" + path + "'");
    import::ImportOptions options;
    options.page = page - 1;
    options.limits = limits;
    auto imported = import::importDocument(path, options);
    if (!imported) return imported.status();
    std::vector<LoadWarning> warnings;
    for (const auto& w : imported->warnings)
        warnings.push_back({w.construct, w.count});
    return LoadedDocument{std::move(imported->list), std::move(warnings), imported->pageCount};
}

} // namespace

bool isJsonPath(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext == ".json";
}

Result<LoadedDocument> loadDocument(const std::string& path, uint32_t page,
                                    const dl::Limits& limits) {
    if (page == 0) return Status(ErrorCode::kInvalidArgument, "pages count from 1");
    return isJsonPath(path) ? loadJson(path, page, limits)
                            : loadThroughImporter(path, page, limits);
}

Status writeJsonFile(const std::string& path, const dl::DisplayList& list) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) return {ErrorCode::kIo, "cannot open '" + path + "' for writing"};
    out << dl::writeJson(list, /*pretty=*/true) << '\n';
    out.close();
    if (!out) return {ErrorCode::kIo, "cannot write '" + path + "'"};
    return Status::ok();
}

std::string formatWarning(const LoadWarning& warning) {
    return "warning: " + warning.construct + " (" + std::to_string(warning.count) +
           "\u00d7) not translated";
}

} // namespace tessera::cli
