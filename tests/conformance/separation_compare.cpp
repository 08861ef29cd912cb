#include "separation_compare.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace tessera::conformance {
namespace {

namespace fs = std::filesystem;

Status parseError(const std::string& origin, int line, const std::string& what) {
    return {ErrorCode::kParse, origin + ":" + std::to_string(line) + ": " + what};
}

/// `count − 1` whitespace-separated fields, then the rest of the line; empty for blank and `#`
/// lines (the rule of expectation_tables.h).
std::vector<std::string> splitRow(const std::string& line, size_t count) {
    std::vector<std::string> fields;
    size_t pos = line.find_first_not_of(" \t\r");
    if (pos == std::string::npos || line[pos] == '#') return fields;
    while (pos != std::string::npos && fields.size() + 1 < count) {
        const size_t end = line.find_first_of(" \t\r", pos);
        fields.push_back(line.substr(pos, end == std::string::npos ? end : end - pos));
        pos = end == std::string::npos ? end : line.find_first_not_of(" \t\r", end);
    }
    if (pos != std::string::npos) {
        const size_t last = line.find_last_not_of(" \t\r");
        fields.push_back(line.substr(pos, last + 1 - pos));
    }
    return fields;
}

/// Splits on single tabs (FEATURES.tsv).
std::vector<std::string> splitTabs(const std::string& line) {
    std::vector<std::string> fields;
    size_t start = 0;
    for (;;) {
        const size_t tab = line.find('\t', start);
        fields.push_back(line.substr(start, tab == std::string::npos ? tab : tab - start));
        if (tab == std::string::npos) break;
        start = tab + 1;
    }
    if (!fields.empty() && !fields.back().empty() && fields.back().back() == '\r')
        fields.back().pop_back();
    return fields;
}

int hexDigit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    return -1;
}

bool isProcessInk(const std::string& name) {
    for (const char* process : render::kProcessInkNames)
        if (name == process) return true;
    return false;
}

} // namespace

Result<std::vector<SeparationCase>> parseSeparationCases(const std::string& text,
                                                         const std::string& origin) {
    std::vector<SeparationCase> cases;
    std::set<std::string> ids;
    std::istringstream in(text);
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
        const auto fields = splitRow(line, 4);
        if (fields.empty()) continue;
        if (fields.size() < 4)
            return parseError(origin, number, "want: case_id document page note");
        SeparationCase c{fields[0], fields[1], 0, fields[3]};
        auto [ptr, ec] =
            std::from_chars(fields[2].data(), fields[2].data() + fields[2].size(), c.page);
        if (ec != std::errc() || ptr != fields[2].data() + fields[2].size() || c.page == 0)
            return parseError(origin, number, "page '" + fields[2] + "' is not a page number");
        if (!ids.insert(c.id).second)
            return parseError(origin, number, "'" + c.id + "' is listed twice");
        cases.push_back(std::move(c));
    }
    return cases;
}

Result<std::vector<SeparationCase>> loadSeparationCases(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return Status(ErrorCode::kIo, "cannot read '" + path + "'");
    std::ostringstream text;
    text << in.rdbuf();
    return parseSeparationCases(text.str(), path);
}

Result<std::vector<std::string>> expectedSeparationDocuments(const std::string& corpusDir) {
    const fs::path corpus(corpusDir);
    std::error_code ec;
    std::vector<std::string> gsExamples, pdfjs;
    for (const auto& entry : fs::directory_iterator(corpus / "ghostscript-examples", ec))
        if (entry.path().extension() == ".pdf")
            gsExamples.push_back("ghostscript-examples/" + entry.path().filename().string());
    if (ec) return Status(ErrorCode::kNotFound, "no " + (corpus / "ghostscript-examples").string());
    std::ifstream features(corpus / "pdfjs" / "FEATURES.tsv");
    if (!features)
        return Status(ErrorCode::kNotFound, "no " + (corpus / "pdfjs/FEATURES.tsv").string());
    std::set<std::string> seen;
    std::string line;
    while (std::getline(features, line)) {
        const auto fields = splitTabs(line);
        if (fields.size() < 4) continue;
        std::istringstream tags(fields[3]);
        std::string tag;
        bool wanted = false;
        while (tags >> tag)
            wanted = wanted || tag == "Separation" || tag == "DeviceN" || tag == "DeviceCMYK";
        if (!wanted || !fs::exists(corpus / "pdfjs" / "pdfs" / fields[0])) continue;
        if (seen.insert(fields[0]).second) pdfjs.push_back("pdfjs/pdfs/" + fields[0]);
    }
    std::sort(gsExamples.begin(), gsExamples.end());
    std::sort(pdfjs.begin(), pdfjs.end());
    gsExamples.insert(gsExamples.end(), pdfjs.begin(), pdfjs.end());
    return gsExamples;
}

Result<std::string> unescapeInkName(const std::string& escaped) {
    std::string name;
    for (size_t i = 0; i < escaped.size(); ++i) {
        if (escaped[i] != '%') {
            name += escaped[i];
            continue;
        }
        const int hi = i + 2 < escaped.size() ? hexDigit(escaped[i + 1]) : -1;
        const int lo = hi >= 0 ? hexDigit(escaped[i + 2]) : -1;
        if (lo < 0) return Status(ErrorCode::kParse, "bad %XX escape in '" + escaped + "'");
        name += char(hi * 16 + lo);
        i += 2;
    }
    return name;
}

Result<std::vector<std::string>> listSeparationInks(const std::string& dir,
                                                    const std::string& stem) {
    std::vector<std::string> inks;
    std::error_code ec;
    const std::string open = stem + "(", close = ").tif";
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
        const std::string file = entry.path().filename().string();
        if (file.size() <= open.size() + close.size() || !file.starts_with(open) ||
            !file.ends_with(close))
            continue;
        auto name =
            unescapeInkName(file.substr(open.size(), file.size() - open.size() - close.size()));
        if (!name) return name.status();
        if (imageio::separationFileName(stem, *name) != file)
            return Status(ErrorCode::kParse,
                          "'" + file + "' does not map back through separationFileName");
        inks.push_back(std::move(*name));
    }
    if (ec) return Status(ErrorCode::kIo, "cannot list '" + dir + "': " + ec.message());
    std::sort(inks.begin(), inks.end());
    return inks;
}

std::vector<std::string> spotOrderFromGsLog(const std::string& log) {
    static const std::string kTag = "%%SeparationColor: \"";
    static const std::string kEnd = "\" 100% ink";
    std::vector<std::string> order;
    std::istringstream in(log);
    std::string line;
    while (std::getline(in, line)) {
        const size_t start = line.find(kTag);
        if (start == std::string::npos) continue;
        const size_t end = line.rfind(kEnd);
        if (end == std::string::npos || end < start + kTag.size()) continue;
        std::string name = line.substr(start + kTag.size(), end - start - kTag.size());
        if (std::find(order.begin(), order.end(), name) == order.end())
            order.push_back(std::move(name));
    }
    return order;
}

std::vector<std::string> orderSpots(const std::vector<std::string>& inks,
                                    const std::vector<std::string>& order) {
    std::vector<std::string> rest;
    for (const std::string& ink : inks)
        if (!isProcessInk(ink)) rest.push_back(ink);
    std::sort(rest.begin(), rest.end());
    std::vector<std::string> spots;
    for (const std::string& name : order) {
        auto it = std::find(rest.begin(), rest.end(), name);
        if (it == rest.end()) continue;
        spots.push_back(name);
        rest.erase(it);
    }
    spots.insert(spots.end(), rest.begin(), rest.end());
    return spots;
}

render::NChannelImage cropTopLeft(const render::NChannelImage& image, uint32_t width,
                                  uint32_t height) {
    render::NChannelImage out(width, height, image.spots(), image.depth());
    for (uint32_t y = 0; y < height; ++y)
        std::memcpy(out.data() + y * out.strideBytes(), image.data() + y * image.strideBytes(),
                    out.strideBytes());
    return out;
}

imageio::GrayPlane cropTopLeft(const imageio::GrayPlane& plane, uint32_t width, uint32_t height) {
    imageio::GrayPlane out{width, height, std::vector<float>(size_t(width) * height)};
    for (uint32_t y = 0; y < height; ++y)
        std::copy_n(plane.samples.begin() + ptrdiff_t(size_t(y) * plane.width), width,
                    out.samples.begin() + ptrdiff_t(size_t(y) * width));
    return out;
}

render::RgbaImage cropTopLeft(const render::RgbaImage& image, uint32_t width, uint32_t height) {
    render::RgbaImage out(width, height);
    for (uint32_t y = 0; y < height; ++y)
        std::memcpy(out.data() + size_t(y) * width * 4, image.pixel(0, y), size_t(width) * 4);
    return out;
}

namespace {

/// Per pixel: is it an edge pixel of `gs` (its 3×3 neighbourhood spans more than edgeStep)?
std::vector<uint8_t> edgeMask(const imageio::GrayPlane& gs, uint32_t edgeStep) {
    const uint32_t w = gs.width, h = gs.height;
    std::vector<int> level(size_t(w) * h);
    for (size_t i = 0; i < level.size(); ++i)
        level[i] = int(std::lround((1.0f - gs.samples[i]) * 255.0f));
    std::vector<uint8_t> edge(level.size(), 0);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            int lo = level[size_t(y) * w + x], hi = lo;
            for (uint32_t ny = y ? y - 1 : 0; ny <= std::min(h - 1, y + 1); ++ny)
                for (uint32_t nx = x ? x - 1 : 0; nx <= std::min(w - 1, x + 1); ++nx) {
                    lo = std::min(lo, level[size_t(ny) * w + nx]);
                    hi = std::max(hi, level[size_t(ny) * w + nx]);
                }
            edge[size_t(y) * w + x] = uint32_t(hi - lo) > edgeStep;
        }
    return edge;
}

} // namespace

PlaneStats comparePlane(const render::NChannelImage& tessera, uint32_t channel,
                        const imageio::GrayPlane& gs, const PlaneTarget& target) {
    PlaneStats s;
    s.ink = tessera.channelName(channel);
    const uint32_t w = gs.width, h = gs.height;
    s.pixels = uint64_t(w) * h;
    if (s.pixels == 0) return s;
    const std::vector<uint8_t> edges = edgeMask(gs, target.edgeStep);
    const double over = double(target.overDelta);
    double sum = 0, interiorSum = 0, tSum = 0, gSum = 0;
    for (uint32_t y = 0; y < h; ++y) {
        for (uint32_t x = 0; x < w; ++x) {
            const size_t i = size_t(y) * w + x;
            const bool edge = edges[i] != 0;
            const double t = double(tessera.sample(x, y, channel)) * 255.0;
            const double g = (1.0 - double(gs.samples[i])) * 255.0;
            const double d = std::fabs(t - g);
            sum += d;
            tSum += t;
            gSum += g;
            s.maxDelta = std::max(s.maxDelta, uint32_t(std::lround(d)));
            const bool differs = d > over;
            s.pixelsOver += differs;
            if (edge) {
                ++s.edgePixels;
            } else {
                interiorSum += d;
                s.interiorOver += differs;
            }
        }
    }
    const double n = double(s.pixels);
    s.meanAbs = sum / n;
    s.tesseraInk = tSum / n;
    s.gsInk = gSum / n;
    const uint64_t interior = s.pixels - s.edgePixels;
    s.interiorMeanAbs = interior ? interiorSum / double(interior) : 0;
    return s;
}

render::RgbaImage planeDiffImage(const render::NChannelImage& tessera, uint32_t channel,
                                 const imageio::GrayPlane& gs, const PlaneTarget& target) {
    const uint32_t w = gs.width, h = gs.height;
    render::RgbaImage image(w * 3, h);
    const std::vector<uint8_t> edges = edgeMask(gs, target.edgeStep);
    auto put = [&](uint32_t x, uint32_t y, uint8_t r, uint8_t g, uint8_t b) {
        uint8_t* p = image.data() + (size_t(y) * image.width() + x) * 4;
        p[0] = r, p[1] = g, p[2] = b, p[3] = 255;
    };
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const size_t i = size_t(y) * w + x;
            const double g = (1.0 - double(gs.samples[i])) * 255.0;
            const double t = double(tessera.sample(x, y, channel)) * 255.0;
            const auto gray = [](double ink) { return uint8_t(std::lround(255.0 - ink)); };
            put(x, y, gray(g), gray(g), gray(g));
            put(w + x, y, gray(t), gray(t), gray(t));
            const uint8_t faded = uint8_t(255 - std::lround(g * 0.25));
            if (std::fabs(t - g) <= double(target.overDelta))
                put(2 * w + x, y, faded, faded, faded);
            else if (edges[i])
                put(2 * w + x, y, 255, 160, 0);
            else
                put(2 * w + x, y, 230, 0, 0);
        }
    return image;
}

bool meetsTarget(const PlaneStats& plane, const PlaneTarget& target) {
    return plane.meanAbs <= target.maxMeanAbs &&
           plane.percentInteriorOver() <= target.maxInteriorOverPercent;
}

std::string describePlane(const PlaneStats& p, const PlaneTarget& target) {
    char text[256];
    std::snprintf(
        text, sizeof text,
        "%s mean %.2f (interior %.2f), %.2f%% > %u (%.2f%% interior), ink %.1f vs gs %.1f",
        p.ink.c_str(), p.meanAbs, p.interiorMeanAbs, p.percentOver(), target.overDelta,
        p.percentInteriorOver(), p.tesseraInk, p.gsInk);
    return text;
}

} // namespace tessera::conformance
