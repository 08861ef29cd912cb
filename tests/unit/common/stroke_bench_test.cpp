// Speed measurement, not a timed test: DISABLED_ by default, run with
//   tessera_common_tests --gtest_also_run_disabled_tests --gtest_filter='*Bench*'
// It strokes every stroked path of boston.svg (1,800 thin strokes) as the CPU backend would at
// 1920×1080 and prints the time per frame. The tiny SVG reader here knows only that file's
// syntax (absolute M/L/C/Z, one group transform).
#include "tessera/render/stroke.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <gtest/gtest.h>
#include <sstream>
#include <string>

namespace tessera::render {
namespace {

struct ScenePath {
    std::vector<dl::Verb> verbs;
    std::vector<dl::Point> points;
    float width = 1;
};

bool parsePathData(const std::string& d, ScenePath& out) {
    std::istringstream in(d);
    char command = 0;
    std::string token;
    auto readPoint = [&](dl::Point& p) {
        char comma;
        return static_cast<bool>(in >> p.x >> comma >> p.y) && comma == ',';
    };
    while (in >> std::ws && !in.eof()) {
        const int c = in.peek();
        if (std::isalpha(c)) {
            command = static_cast<char>(in.get());
            if (command == 'Z') out.verbs.push_back(dl::Verb::kClose);
            continue;
        }
        dl::Point p[3];
        if (command == 'M' && readPoint(p[0])) {
            out.verbs.push_back(dl::Verb::kMoveTo);
            out.points.push_back(p[0]);
            command = 'L';
        } else if (command == 'L' && readPoint(p[0])) {
            out.verbs.push_back(dl::Verb::kLineTo);
            out.points.push_back(p[0]);
        } else if (command == 'C' && readPoint(p[0]) && readPoint(p[1]) && readPoint(p[2])) {
            out.verbs.push_back(dl::Verb::kCubicTo);
            out.points.insert(out.points.end(), p, p + 3);
        } else {
            return false;
        }
    }
    return true;
}

/// The value of attribute `name` inside element text `e`, or "".
std::string attribute(const std::string& e, const std::string& name) {
    const size_t at = e.find(" " + name + "=\"");
    if (at == std::string::npos) return {};
    const size_t begin = at + name.size() + 3, end = e.find('"', begin);
    return e.substr(begin, end - begin);
}

std::vector<ScenePath> loadBostonStrokes() {
    std::ifstream file(std::string(TESSERA_SCENES_DIR) + "/boston.svg");
    std::stringstream text;
    text << file.rdbuf();
    const std::string svg = text.str();
    std::vector<ScenePath> paths;
    for (size_t at = svg.find("<path "); at != std::string::npos; at = svg.find("<path ", at + 1)) {
        const std::string e = svg.substr(at, svg.find('>', at) - at);
        const std::string stroke = attribute(e, "stroke"), width = attribute(e, "stroke-width");
        if (stroke.empty() || stroke == "none" || width.empty()) continue;
        ScenePath p;
        p.width = std::stof(width);
        if (p.width > 0 && parsePathData(attribute(e, "d"), p)) paths.push_back(std::move(p));
    }
    return paths;
}

TEST(StrokeBench, DISABLED_BostonStrokesAt1080p) {
    const std::vector<ScenePath> paths = loadBostonStrokes();
    ASSERT_GT(paths.size(), 1000u);
    // viewBox 761×682 fitted into 1920×1080, then the file's scale(1,-1) translate(0,-682).
    const float s = 1080.0f / 682.0f;
    const dl::Affine m =
        dl::Affine::translate(0, -682).then(dl::Affine::scale(1, -1)).then(dl::Affine::scale(s, s));
    Stroker stroker;
    FlatPath out;
    StrokeParams params;
    params.miterLimit = 4;
    const char* framesEnv = std::getenv("TESSERA_BENCH_FRAMES");
    const int frames = framesEnv ? std::max(1, std::atoi(framesEnv)) : 50;
    size_t points = 0, inputPoints = 0;
    for (const ScenePath& p : paths)
        inputPoints += p.points.size();
    double best = 1e30;
    for (int f = 0; f < frames; ++f) {
        const auto start = std::chrono::steady_clock::now();
        for (const ScenePath& p : paths) {
            out.clear(); // as a rasterizer would, per path
            params.width = p.width;
            stroker.stroke(p.verbs, p.points, m, params, kDefaultTolerance, out);
            points += out.points.size();
        }
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                .count();
        best = std::min(best, ms);
    }
    std::printf("boston: %zu stroked paths, %zu input points, %zu outline points/frame, "
                "best %.3f ms/frame (flatten + stroke only)\n",
                paths.size(), inputPoints, points / frames, best);
    EXPECT_GT(points, 0u);
}

} // namespace
} // namespace tessera::render
