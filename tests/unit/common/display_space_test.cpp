// DisplayTransform and the embedded OpenColorIO config (display_space.h). Expected values come
// from the published definitions, computed here: the IEC 61966-2-1 sRGB transfer function, the
// ITU-R BT.1886 EOTF with black level 0, and RGB-to-XYZ matrices built from the Rec.709 and
// DCI-P3 primaries with the D65 white (SMPTE RP 177's method).
#include "tessera/render/display_space.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <random>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

namespace tessera::render {
namespace {

using Matrix = std::array<std::array<double, 3>, 3>;

double srgbDecode(double v) {
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}
/// d srgbDecode / dv, increasing in v.
double srgbDecodeSlope(double v) {
    return v <= 0.04045 ? 1.0 / 12.92 : 2.4 / 1.055 * std::pow((v + 0.055) / 1.055, 1.4);
}
double srgbEncode(double x) {
    return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
}
double bt1886Encode(double x) { return std::pow(x, 1.0 / 2.4); }

Matrix multiply(const Matrix& a, const Matrix& b) {
    Matrix m{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k)
                m[i][j] += a[i][k] * b[k][j];
    return m;
}

Matrix inverse(const Matrix& m) {
    const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                       m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                       m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    Matrix r{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            // Cofactor of (j, i), by cyclic indices.
            const int a = (j + 1) % 3, b = (j + 2) % 3, c = (i + 1) % 3, d = (i + 2) % 3;
            r[i][j] = (m[a][c] * m[b][d] - m[a][d] * m[b][c]) / det;
        }
    return r;
}

/// The RGB-to-XYZ matrix of primaries r, g, b and white w, each an (x, y) chromaticity.
Matrix rgbToXyz(const double r[2], const double g[2], const double b[2], const double w[2]) {
    auto xyz = [](const double c[2]) {
        return std::array<double, 3>{c[0] / c[1], 1.0, (1.0 - c[0] - c[1]) / c[1]};
    };
    const std::array<double, 3> pr = xyz(r), pg = xyz(g), pb = xyz(b), pw = xyz(w);
    const Matrix primaries = {
        {{pr[0], pg[0], pb[0]}, {pr[1], pg[1], pb[1]}, {pr[2], pg[2], pb[2]}}};
    const Matrix inv = inverse(primaries);
    Matrix m = primaries;
    for (int j = 0; j < 3; ++j) {
        const double scale = inv[j][0] * pw[0] + inv[j][1] * pw[1] + inv[j][2] * pw[2];
        for (int i = 0; i < 3; ++i)
            m[i][j] *= scale;
    }
    return m;
}

constexpr double kD65[2] = {0.3127, 0.3290};

/// Linear Rec.709 RGB to linear P3-D65 RGB, from the published primaries.
Matrix rec709ToP3() {
    const double r709[2] = {0.64, 0.33}, g709[2] = {0.30, 0.60}, b709[2] = {0.15, 0.06};
    const double rP3[2] = {0.680, 0.320}, gP3[2] = {0.265, 0.690}, bP3[2] = {0.150, 0.060};
    return multiply(inverse(rgbToXyz(rP3, gP3, bP3, kD65)), rgbToXyz(r709, g709, b709, kD65));
}

/// The expected conversion of one un-premultiplied sRGB color (in [0, 1]) into `space`, as
/// encoded values in [0, 1].
std::array<double, 3> expectedColor(const std::string& space, const std::array<double, 3>& srgb) {
    std::array<double, 3> linear{};
    for (int c = 0; c < 3; ++c)
        linear[c] = srgbDecode(srgb[c]);
    if (space == "Linear sRGB") return linear;
    if (space == "Rec.709")
        return {bt1886Encode(linear[0]), bt1886Encode(linear[1]), bt1886Encode(linear[2])};
    if (space == "Display P3") {
        static const Matrix m = rec709ToP3();
        std::array<double, 3> out{};
        for (int i = 0; i < 3; ++i)
            out[i] = srgbEncode(m[i][0] * linear[0] + m[i][1] * linear[1] + m[i][2] * linear[2]);
        return out;
    }
    return srgb;
}

/// expectedColor for a premultiplied RGBA8 pixel: the bytes the conversion should give.
std::array<int, 4> expectedPixel(const std::string& space, const uint8_t p[4]) {
    if (p[3] == 0) return {p[0], p[1], p[2], p[3]};
    const double a = p[3];
    const std::array<double, 3> out = expectedColor(space, {p[0] / a, p[1] / a, p[2] / a});
    std::array<int, 4> bytes{0, 0, 0, p[3]};
    for (int c = 0; c < 3; ++c)
        bytes[c] = int(std::lround(std::clamp(out[c], 0.0, 1.0) * a));
    return bytes;
}

std::shared_ptr<const DisplayTransform> make(const std::string& name) {
    Result<std::shared_ptr<const DisplayTransform>> t = DisplayTransform::create(name);
    EXPECT_TRUE(t.isOk()) << name << ": " << t.status().toString();
    return t.isOk() ? t.value() : nullptr;
}

std::array<int, 4> convertOne(const DisplayTransform& t, std::array<uint8_t, 4> p) {
    t.apply(p.data(), 1);
    return {p[0], p[1], p[2], p[3]};
}

/// Random valid premultiplied RGBA8 pixels (each color byte <= alpha); every 8th is opaque and
/// every 16th transparent black.
std::vector<uint8_t> randomPremultiplied(size_t pixels, uint32_t seed) {
    std::mt19937 rng(seed);
    std::vector<uint8_t> data(pixels * 4);
    for (size_t i = 0; i < pixels; ++i) {
        uint8_t* p = &data[i * 4];
        const uint32_t a = i % 16 == 0 ? 0 : i % 8 == 0 ? 255 : rng() % 256;
        for (int c = 0; c < 3; ++c)
            p[c] = uint8_t(a == 0 ? 0 : rng() % (a + 1));
        p[3] = uint8_t(a);
    }
    return data;
}

const char* const kSpaces[] = {"sRGB", "Linear sRGB", "Display P3", "Rec.709"};

TEST(DisplaySpace, NamesListedFromTheEmbeddedConfig) {
    const std::vector<std::string> names = displaySpaceNames();
    for (const char* space : kSpaces)
        EXPECT_NE(std::find(names.begin(), names.end(), space), names.end()) << space;
    EXPECT_EQ(names.front(), kRenderingSpaceName);
}

TEST(DisplaySpace, SrgbIsIdentity) {
    auto t = make("sRGB");
    ASSERT_NE(t, nullptr);
    EXPECT_TRUE(t->isIdentity());
    EXPECT_EQ(t->name(), "sRGB");
    std::vector<uint8_t> pixels = randomPremultiplied(4096, 1);
    const std::vector<uint8_t> before = pixels;
    t->apply(pixels.data(), 4096);
    EXPECT_EQ(pixels, before);
    for (const char* space : {"Linear sRGB", "Display P3", "Rec.709"}) {
        auto other = make(space);
        ASSERT_NE(other, nullptr);
        EXPECT_FALSE(other->isIdentity()) << space;
    }
}

TEST(DisplaySpace, CreateIsCachedPerName) {
    auto a = make("Display P3");
    auto b = make("Display P3");
    ASSERT_NE(a, nullptr);
    EXPECT_EQ(a.get(), b.get());
}

TEST(DisplaySpace, MidGrayToLinear) {
    // sRGB 128/255 = 0.50196 decodes to 0.21586 linear; 0.21586 × 255 = 55.04 → 55.
    EXPECT_NEAR(srgbDecode(128.0 / 255.0), 0.2158, 1e-4);
    auto t = make("Linear sRGB");
    ASSERT_NE(t, nullptr);
    EXPECT_EQ(convertOne(*t, {128, 128, 128, 255}), (std::array<int, 4>{55, 55, 55, 255}));
}

TEST(DisplaySpace, EveryOpaqueGrayMatchesTheFormula) {
    for (const char* space : kSpaces) {
        auto t = make(space);
        ASSERT_NE(t, nullptr);
        std::vector<uint8_t> pixels(256 * 4);
        for (int v = 0; v < 256; ++v)
            pixels[v * 4] = pixels[v * 4 + 1] = pixels[v * 4 + 2] = uint8_t(v),
                       pixels[v * 4 + 3] = 255;
        std::vector<uint8_t> input = pixels;
        t->apply(pixels.data(), 256);
        int exact = 0;
        for (int v = 0; v < 256; ++v) {
            const std::array<int, 4> want = expectedPixel(space, &input[v * 4]);
            for (int c = 0; c < 3; ++c)
                EXPECT_NEAR(pixels[v * 4 + c], want[c], 1) << space << " gray " << v;
            exact += pixels[v * 4] == want[0];
        }
        // ±1 only where the exact value lies within float noise of a rounding tie.
        EXPECT_GE(exact, 254) << space;
    }
}

TEST(DisplaySpace, WhiteStaysWhiteAndBlackStaysBlackInEverySpace) {
    const std::vector<std::string> names = displaySpaceNames();
    ASSERT_FALSE(names.empty());
    for (const std::string& space : names) {
        auto t = make(space);
        ASSERT_NE(t, nullptr);
        EXPECT_EQ(convertOne(*t, {255, 255, 255, 255}), (std::array<int, 4>{255, 255, 255, 255}))
            << space;
        EXPECT_EQ(convertOne(*t, {0, 0, 0, 255}), (std::array<int, 4>{0, 0, 0, 255})) << space;
        EXPECT_EQ(convertOne(*t, {128, 128, 128, 128}), (std::array<int, 4>{128, 128, 128, 128}))
            << space << ": white at alpha 128";
        EXPECT_EQ(convertOne(*t, {0, 0, 0, 0}), (std::array<int, 4>{0, 0, 0, 0})) << space;
    }
}

TEST(DisplaySpace, SrgbRedToDisplayP3FollowsThePublishedPrimaries) {
    // Linear Rec.709 red is the first column of the Rec.709-to-P3 matrix.
    const Matrix m = rec709ToP3();
    EXPECT_NEAR(m[0][0], 0.8225, 1e-4);
    EXPECT_NEAR(m[1][0], 0.0332, 1e-4);
    EXPECT_NEAR(m[2][0], 0.0171, 1e-4);
    for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(m[i][0] + m[i][1] + m[i][2], 1.0, 1e-12) << "white must map to white";
    std::array<int, 4> want{0, 0, 0, 255};
    for (int c = 0; c < 3; ++c)
        want[c] = int(std::lround(srgbEncode(m[c][0]) * 255.0));
    EXPECT_EQ(want, (std::array<int, 4>{234, 51, 35, 255})); // 233.96, 51.07, 35.33
    auto t = make("Display P3");
    ASSERT_NE(t, nullptr);
    EXPECT_EQ(convertOne(*t, {255, 0, 0, 255}), want);
}

TEST(DisplaySpace, RandomPixelsMatchTheFormulaInEverySpace) {
    const std::vector<uint8_t> input = randomPremultiplied(20000, 2);
    for (const char* space : kSpaces) {
        auto t = make(space);
        ASSERT_NE(t, nullptr);
        std::vector<uint8_t> pixels = input;
        t->apply(pixels.data(), 20000);
        int worst = 0;
        for (size_t i = 0; i < 20000; ++i) {
            const std::array<int, 4> want = expectedPixel(space, &input[i * 4]);
            EXPECT_EQ(pixels[i * 4 + 3], input[i * 4 + 3]);
            for (int c = 0; c < 3; ++c) {
                EXPECT_LE(pixels[i * 4 + c], pixels[i * 4 + 3]) << "not premultiplied";
                worst = std::max(worst, std::abs(pixels[i * 4 + c] - want[c]));
            }
        }
        EXPECT_LE(worst, 1) << space;
    }
}

TEST(DisplaySpace, PremultipliedAlpha128RoundTrips) {
    auto t = make("Display P3");
    ASSERT_NE(t, nullptr);
    const Matrix back = inverse(rec709ToP3());
    for (int r = 0; r <= 128; r += 8)
        for (int g = 0; g <= 128; g += 16)
            for (int b = 0; b <= 128; b += 32) {
                const uint8_t in[4] = {uint8_t(r), uint8_t(g), uint8_t(b), 128};
                const std::array<int, 4> out = convertOne(*t, {in[0], in[1], in[2], in[3]});
                const std::array<int, 4> want = expectedPixel("Display P3", in);
                ASSERT_EQ(out[3], 128);
                for (int c = 0; c < 3; ++c)
                    EXPECT_NEAR(out[c], want[c], 1) << r << " " << g << " " << b;
                // Back to linear sRGB with the inverse formula: equal to the input's linear
                // value up to the output's quantization (1.5 steps of 1/128: rounding plus the
                // ±1 above), carried through the decode's slope and the inverse matrix.
                double linearP3[3], slack[3];
                for (int c = 0; c < 3; ++c) {
                    linearP3[c] = srgbDecode(out[c] / 128.0);
                    slack[c] = srgbDecodeSlope(std::min(1.0, (out[c] + 1.5) / 128.0)) * 1.5 / 128;
                }
                for (int c = 0; c < 3; ++c) {
                    double linear = 0, bound = 1e-9;
                    for (int j = 0; j < 3; ++j) {
                        linear += back[c][j] * linearP3[j];
                        bound += std::abs(back[c][j]) * slack[j];
                    }
                    EXPECT_NEAR(linear, srgbDecode(in[c] / 128.0), bound)
                        << r << " " << g << " " << b << " channel " << c;
                }
            }
}

TEST(DisplaySpace, UnknownNameListsTheKnownOnes) {
    Result<std::shared_ptr<const DisplayTransform>> t = DisplayTransform::create("Adobe RGB");
    ASSERT_FALSE(t.isOk());
    EXPECT_EQ(t.status().code(), ErrorCode::kInvalidArgument);
    const std::string message = t.status().message();
    EXPECT_NE(message.find("\"Adobe RGB\""), std::string::npos) << message;
    for (const char* space : kSpaces)
        EXPECT_NE(message.find(std::string("\"") + space + "\""), std::string::npos) << message;
    // Names are exact: a role name or another spelling is not a display space.
    EXPECT_FALSE(DisplayTransform::create("scene_linear").isOk());
    EXPECT_FALSE(DisplayTransform::create("display p3").isOk());
}

/// Points TESSERA_OCIO_CONFIG at a file with `text` for the scope; restores the embedded config.
class ScopedConfigFile {
  public:
    explicit ScopedConfigFile(const std::string& text, bool create = true)
        : mPath(std::filesystem::temp_directory_path() /
                ("tessera_ocio_test_" + std::to_string(::getpid()) + ".ocio")) {
        if (create) std::ofstream(mPath) << text;
        ::setenv("TESSERA_OCIO_CONFIG", mPath.c_str(), 1);
    }
    ~ScopedConfigFile() {
        ::unsetenv("TESSERA_OCIO_CONFIG");
        std::error_code ignored;
        std::filesystem::remove(mPath, ignored);
    }
    std::string path() const { return mPath.string(); }

  private:
    std::filesystem::path mPath;
};

TEST(DisplaySpace, BrokenConfigIsAClearError) {
    auto held = make("Display P3"); // made from the embedded config, held across the switch
    ASSERT_NE(held, nullptr);
    {
        ScopedConfigFile config("ocio_profile_version: 2\ncolorspaces: [this is: not: yaml\n");
        Result<std::shared_ptr<const DisplayTransform>> t = DisplayTransform::create("Display P3");
        ASSERT_FALSE(t.isOk());
        EXPECT_EQ(t.status().code(), ErrorCode::kParse);
        EXPECT_NE(t.status().message().find(config.path()), std::string::npos)
            << t.status().message();
        EXPECT_TRUE(displaySpaceNames().empty());
    }
    {
        ScopedConfigFile missing("", /*create=*/false);
        Result<std::shared_ptr<const DisplayTransform>> t = DisplayTransform::create("sRGB");
        ASSERT_FALSE(t.isOk());
        EXPECT_EQ(t.status().code(), ErrorCode::kIo);
        EXPECT_NE(t.status().message().find(missing.path()), std::string::npos);
    }
    {
        // A valid config without the rendering space.
        ScopedConfigFile noSrgb("ocio_profile_version: 2\nroles:\n  default: raw\n"
                                "file_rules:\n  - !<Rule> {name: Default, colorspace: default}\n"
                                "displays:\n  d:\n    - !<View> {name: v, colorspace: raw}\n"
                                "colorspaces:\n  - !<ColorSpace>\n    name: raw\n");
        Result<std::shared_ptr<const DisplayTransform>> t = DisplayTransform::create("raw");
        ASSERT_FALSE(t.isOk());
        EXPECT_EQ(t.status().code(), ErrorCode::kInvalidArgument) << t.status().toString();
        EXPECT_NE(t.status().message().find("\"sRGB\""), std::string::npos);
    }
    // Back on the embedded config; the transform held meanwhile still works.
    EXPECT_EQ(convertOne(*held, {255, 0, 0, 255}), (std::array<int, 4>{234, 51, 35, 255}));
    auto again = make("Display P3");
    ASSERT_NE(again, nullptr);
    EXPECT_EQ(convertOne(*again, {255, 0, 0, 255}), (std::array<int, 4>{234, 51, 35, 255}));
}

TEST(DisplaySpace, ConcurrentApplyEqualsSingleThreaded) {
    constexpr size_t kPixels = 640 * 480;
    const std::vector<uint8_t> input = randomPremultiplied(kPixels, 3);
    for (const char* space : {"Display P3", "Rec.709"}) {
        auto t = make(space);
        ASSERT_NE(t, nullptr);
        std::vector<uint8_t> single = input;
        t->apply(single.data(), kPixels);
        // Four threads, each over a whole copy, at once; then four over quarters of one image.
        std::vector<std::vector<uint8_t>> copies(4, input);
        std::vector<uint8_t> shared = input;
        {
            std::vector<std::jthread> threads;
            for (size_t k = 0; k < 4; ++k)
                threads.emplace_back([&, k] { t->apply(copies[k].data(), kPixels); });
        }
        {
            std::vector<std::jthread> threads;
            for (size_t k = 0; k < 4; ++k)
                threads.emplace_back(
                    [&, k] { t->apply(shared.data() + k * kPixels, kPixels / 4); });
        }
        for (size_t k = 0; k < 4; ++k)
            EXPECT_EQ(copies[k], single) << space << " thread " << k;
        EXPECT_EQ(shared, single) << space;
    }
}

/// A page-like 1920×1080 frame: white paper, flat fills, a gradient band and antialiased edges.
std::vector<uint8_t> pageLikeFrame(uint32_t width, uint32_t height) {
    std::vector<uint8_t> data(size_t(width) * height * 4, 255);
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) {
            uint8_t* p = &data[(size_t(y) * width + x) * 4];
            if (y > 200 && y < 300) { // horizontal gradient
                p[0] = uint8_t(x * 255 / width), p[1] = uint8_t(255 - p[0]), p[2] = 64;
            } else if ((x / 120 + y / 120) % 3 == 0) { // flat tiles with soft edges
                const uint8_t edge = uint8_t(std::min<uint32_t>(255, (x % 120) * 64));
                p[0] = uint8_t(200 * edge / 255), p[1] = uint8_t(30 * edge / 255), p[2] = 90;
            }
        }
    return data;
}

TEST(DisplaySpace, ApplySpeedAt1080p) {
    constexpr uint32_t kWidth = 1920, kHeight = 1080;
    constexpr size_t kPixels = size_t(kWidth) * kHeight;
    const std::vector<uint8_t> noise = randomPremultiplied(kPixels, 4);
    const std::vector<uint8_t> page = pageLikeFrame(kWidth, kHeight);
    for (const char* space : kSpaces) {
        auto t = make(space);
        ASSERT_NE(t, nullptr);
        for (const auto& [label, input] : {std::pair{"noise", &noise}, std::pair{"page", &page}}) {
            std::vector<double> ms;
            for (int rep = 0; rep < 3; ++rep) {
                std::vector<uint8_t> pixels = *input;
                const auto start = std::chrono::steady_clock::now();
                t->apply(pixels.data(), kPixels);
                ms.push_back(std::chrono::duration<double, std::milli>(
                                 std::chrono::steady_clock::now() - start)
                                 .count());
            }
            std::sort(ms.begin(), ms.end());
            std::printf("[ speed    ] DisplayTransform::apply %-11s 1920x1080 %-5s median %.1f ms"
                        " (min %.1f)\n",
                        space, label, ms[1], ms[0]);
        }
    }
}

} // namespace
} // namespace tessera::render
