#include "case_discovery.h"

#include "expectation_tables.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <system_error>

namespace tessera::conformance {
namespace {

namespace fs = std::filesystem;

Status missing(const fs::path& path, const std::string& what) {
    return {ErrorCode::kNotFound, what + " '" + path.string() + "' does not exist"};
}

/// resvg/tests/<area>/<feature>/<name>.svg with <name>.png beside it.
Result<std::vector<ConformanceCase>> listResvg(const fs::path& corpus) {
    const fs::path root = corpus / "resvg" / "tests";
    std::error_code ec;
    if (!fs::is_directory(root, ec)) return missing(root, "resvg test folder");
    std::vector<ConformanceCase> cases;
    for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::end(it);
         it.increment(ec)) {
        if (!it->is_regular_file() || it->path().extension() != ".svg") continue;
        fs::path relative = it->path().lexically_relative(root);
        relative.replace_extension();
        ConformanceCase c;
        c.id = "resvg/" + relative.generic_string();
        c.documentPath = it->path().string();
        fs::path expected = it->path();
        expected.replace_extension(".png");
        if (fs::is_regular_file(expected))
            c.expectedPath = expected.string();
        else
            c.excludedReason = "no expected PNG beside the SVG";
        cases.push_back(std::move(c));
    }
    if (ec) return Status(ErrorCode::kIo, "listing '" + root.string() + "': " + ec.message());
    return cases;
}

/// Names from `pdfDir`/*.pdf and from FEATURES.tsv (which also indexes PDFs the corpus copy
/// lacks).
std::set<std::string> pdfNames(const fs::path& pdfDir, const fs::path& featuresPath) {
    std::set<std::string> names;
    std::error_code ec;
    for (auto it = fs::directory_iterator(pdfDir, ec); !ec && it != fs::end(it); it.increment(ec))
        if (it->path().extension() == ".pdf") names.insert(it->path().stem().string());
    std::ifstream features(featuresPath);
    std::string line;
    while (std::getline(features, line)) {
        const std::string file = line.substr(0, line.find('\t'));
        if (file.size() > 4 && file.ends_with(".pdf"))
            names.insert(file.substr(0, file.size() - 4));
    }
    return names;
}

ConformanceCase pdfiumCase(const fs::path& root, const std::string& name) {
    ConformanceCase c;
    c.id = "pdfium/" + name;
    c.documentPath = (root / "pdf" / (name + ".pdf")).string();
    // The plain expectation is PDFium's AGG render; `_skia` variants exist where Skia differs.
    const fs::path plain = root / "pixel" / (name + "_expected.pdf.0.png");
    if (!fs::is_regular_file(c.documentPath))
        c.excludedReason = "PDF not in the corpus copy (listed in FEATURES.tsv only)";
    else if (!fs::is_regular_file(plain))
        c.excludedReason = "no pixel/" + name + "_expected.pdf.0.png";
    else
        c.expectedPath = plain.string();
    return c;
}

Result<std::vector<ConformanceCase>> listPdfium(const fs::path& corpus) {
    const fs::path root = corpus / "pdfium-pixel";
    std::error_code ec;
    if (!fs::is_directory(root / "pdf", ec)) return missing(root / "pdf", "pdfium folder");
    std::vector<ConformanceCase> cases;
    for (const std::string& name : pdfNames(root / "pdf", root / "FEATURES.tsv"))
        cases.push_back(pdfiumCase(root, name));
    return cases;
}

/// pdfjs/pdfs/NAME.pdf; the expected images are rendered by the runner (reference_renders.h).
Result<std::vector<ConformanceCase>> listPdfjs(const fs::path& corpus) {
    const fs::path root = corpus / "pdfjs";
    std::error_code ec;
    if (!fs::is_directory(root / "pdfs", ec)) return missing(root / "pdfs", "pdfjs folder");
    std::vector<ConformanceCase> cases;
    for (const std::string& name : pdfNames(root / "pdfs", root / "FEATURES.tsv")) {
        ConformanceCase c;
        c.id = "pdfjs/" + name;
        c.documentPath = (root / "pdfs" / (name + ".pdf")).string();
        if (!fs::is_regular_file(c.documentPath))
            c.excludedReason = "PDF not in the corpus copy (listed in FEATURES.tsv only)";
        cases.push_back(std::move(c));
    }
    return cases;
}

/// pdf-differences/DIR/NAME.pdf, every PDF one folder down, in name order.
Result<std::vector<ConformanceCase>> listPdfDifferences(const fs::path& corpus) {
    const fs::path root = corpus / "pdf-differences";
    std::error_code ec;
    if (!fs::is_directory(root, ec)) return missing(root, "pdf-differences folder");
    std::vector<ConformanceCase> cases;
    for (const auto& dir : fs::directory_iterator(root, ec)) {
        if (!dir.is_directory()) continue;
        for (const auto& file : fs::directory_iterator(dir.path(), ec)) {
            if (!file.is_regular_file() || file.path().extension() != ".pdf") continue;
            ConformanceCase c;
            c.id = "pdf-differences/" + dir.path().filename().string() + "/" +
                   file.path().stem().string();
            c.documentPath = file.path().string();
            cases.push_back(std::move(c));
        }
    }
    std::sort(cases.begin(), cases.end(),
              [](const ConformanceCase& a, const ConformanceCase& b) { return a.id < b.id; });
    return cases;
}

Result<std::vector<ConformanceCase>> listSuite(Suite suite, const fs::path& corpus) {
    switch (suite) {
    case Suite::kResvg: return listResvg(corpus);
    case Suite::kPdfium: return listPdfium(corpus);
    case Suite::kPdfjs: return listPdfjs(corpus);
    case Suite::kPdfDifferences: return listPdfDifferences(corpus);
    }
    return Status(ErrorCode::kInvalidArgument, "unknown suite");
}

bool matchesPattern(const std::string& pattern, const ConformanceCase& c, Suite suite) {
    const std::string prefix = std::string(suiteName(suite)) + "/";
    return globMatches(pattern, c.id) || globMatches(pattern, c.id.substr(prefix.size()));
}

} // namespace

Result<Suite> parseSuite(const std::string& name) {
    if (name == "resvg") return Suite::kResvg;
    if (name == "pdfium") return Suite::kPdfium;
    if (name == "pdfjs") return Suite::kPdfjs;
    if (name == "pdf-differences") return Suite::kPdfDifferences;
    return Status(ErrorCode::kInvalidArgument,
                  "unknown suite '" + name + "' (resvg, pdfium, pdfjs, pdf-differences)");
}

const char* suiteName(Suite suite) {
    switch (suite) {
    case Suite::kResvg: return "resvg";
    case Suite::kPdfium: return "pdfium";
    case Suite::kPdfjs: return "pdfjs";
    case Suite::kPdfDifferences: return "pdf-differences";
    }
    return "?";
}

bool judgedByReferences(Suite suite) {
    return suite == Suite::kPdfjs || suite == Suite::kPdfDifferences;
}

std::string caseFileStem(const std::string& id) {
    std::string stem = id;
    for (char& ch : stem)
        if (ch == '/') ch = '_';
    return stem;
}

Result<std::vector<ConformanceCase>> discoverCases(Suite suite, const std::string& corpusDir,
                                                   const std::vector<std::string>& includes) {
    auto all = listSuite(suite, corpusDir);
    if (!all) return all.status();
    if (includes.empty()) {
        std::sort(all->begin(), all->end(), [](auto& a, auto& b) { return a.id < b.id; });
        return all;
    }
    std::vector<ConformanceCase> chosen;
    std::vector<bool> taken(all->size(), false);
    for (const std::string& pattern : includes) {
        bool any = false;
        for (size_t i = 0; i < all->size(); ++i) {
            if (!matchesPattern(pattern, (*all)[i], suite)) continue;
            any = true;
            if (!taken[i]) chosen.push_back((*all)[i]);
            taken[i] = true;
        }
        if (!any)
            return Status(ErrorCode::kNotFound, "include pattern '" + pattern + "' matches no " +
                                                    suiteName(suite) + " case");
    }
    std::sort(chosen.begin(), chosen.end(), [](auto& a, auto& b) { return a.id < b.id; });
    return chosen;
}

Result<std::vector<std::string>> readIncludeFile(const std::string& path) {
    std::ifstream in(path);
    if (!in) return Status(ErrorCode::kIo, "cannot read '" + path + "'");
    std::vector<std::string> patterns;
    std::string line;
    while (std::getline(in, line)) {
        const size_t begin = line.find_first_not_of(" \t\r");
        if (begin == std::string::npos || line[begin] == '#') continue;
        const size_t end = line.find_first_of(" \t\r#", begin);
        patterns.push_back(line.substr(begin, end == std::string::npos ? end : end - begin));
    }
    return patterns;
}

} // namespace tessera::conformance
