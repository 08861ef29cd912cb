// Validator rules for resources: color spaces, functions, ICC profiles, paints, groups, soft
// masks, patterns, images and shadings.
#include "sample_lists.h"

#include <cstring>
#include <limits>

namespace tessera::dl {
namespace {

using testing::expectInvalid;
using testing::linearFunction;
using testing::simpleData;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

/// simpleData() plus a separation space (id 3) over CMYK with tint function 0 (1 → 4).
DisplayListData withSeparation() {
    auto d = simpleData();
    d.functions.push_back(linearFunction(1, 4));
    d.colorSpaces.push_back({ColorSpaceKind::kSeparation, 1, {"Spot"}, kDeviceCMYK, 0, kNone});
    return d;
}

TEST(ValidateColorSpace, DeviceSpacesMustComeFirst) {
    auto d = simpleData();
    d.colorSpaces[1].kind = ColorSpaceKind::kCMYK;
    expectInvalid(d, ErrorCode::kInvalidArgument, "color space 1 must be rgb");
    d = simpleData();
    d.colorSpaces.resize(2);
    expectInvalid(d, ErrorCode::kInvalidArgument, "color spaces 0..2");
}

TEST(ValidateColorSpace, KindAndComponents) {
    auto d = simpleData();
    d.colorSpaces.push_back({static_cast<ColorSpaceKind>(6), 1});
    expectInvalid(d, ErrorCode::kInvalidArgument, "color space 3: kind out of range");
    d = simpleData();
    d.colorSpaces.push_back({ColorSpaceKind::kRGB, 4});
    expectInvalid(d, ErrorCode::kInvalidArgument, "rgb must have 3 components");
    d = simpleData();
    d.colorSpaces.push_back({ColorSpaceKind::kGray, 0});
    expectInvalid(d, ErrorCode::kInvalidArgument, "components must be >= 1");
    d = simpleData();
    d.colorSpaces.push_back({ColorSpaceKind::kGray, 1, {}, kDeviceRGB, kNone, kNone});
    expectInvalid(d, ErrorCode::kInvalidArgument, "device spaces have no");
}

TEST(ValidateColorSpace, Separation) {
    EXPECT_TRUE(validate(withSeparation()).isOk());
    auto d = withSeparation();
    d.colorSpaces[3].colorants.clear();
    expectInvalid(d, ErrorCode::kInvalidArgument, "one colorant name per component");
    d = withSeparation();
    d.colorSpaces[3].components = 2;
    d.colorSpaces[3].colorants.push_back("Other");
    expectInvalid(d, ErrorCode::kInvalidArgument, "separation must have 1 component");
    d = withSeparation();
    d.colorSpaces[3].alternate = kNone;
    expectInvalid(d, ErrorCode::kInvalidArgument, "alternate out of range");
    d = withSeparation();
    d.colorSpaces[3].tintTransform = 5;
    expectInvalid(d, ErrorCode::kInvalidArgument, "tintTransform out of range");
    d = withSeparation();
    d.colorSpaces[3].alternate = kDeviceRGB; // function outputs 4, RGB has 3
    expectInvalid(d, ErrorCode::kInvalidArgument, "tintTransform maps 1 → 4, needs 1 → 3");
    d = withSeparation();
    d.colorSpaces[3].alternate = 3;
    expectInvalid(d, ErrorCode::kInvalidArgument, "alternate refers to the space itself");
}

TEST(ValidateColorSpace, AlternateMustNotBeSpecialOrChain) {
    auto d = withSeparation();
    d.functions.push_back(linearFunction(1, 1));
    d.colorSpaces.push_back({ColorSpaceKind::kSeparation, 1, {"B"}, 3, 1, kNone});
    expectInvalid(
        d, ErrorCode::kInvalidArgument,
        "color space 4: alternate must be a gray, rgb, cmyk or icc space, not separation");
    d = withSeparation();
    d.iccProfiles.push_back({3, {1, 2, 3}});
    d.colorSpaces.push_back({ColorSpaceKind::kICC, 3, {}, kNone, kNone, 0});
    d.colorSpaces.push_back({ColorSpaceKind::kICC, 3, {}, 4, kNone, 0});
    expectInvalid(d, ErrorCode::kInvalidArgument,
                  "color space 5: an icc space's alternate must be a device space");
}

TEST(ValidateColorSpace, DeviceN) {
    auto d = simpleData();
    d.functions.push_back(linearFunction(2, 3));
    d.colorSpaces.push_back({ColorSpaceKind::kDeviceN, 2, {"A", "B"}, kDeviceRGB, 0, kNone});
    EXPECT_TRUE(validate(d).isOk());
    d.colorSpaces[3].colorants.pop_back();
    expectInvalid(d, ErrorCode::kInvalidArgument, "one colorant name per component, got 1");
    d.colorSpaces[3].colorants = {"A", "B", "C"};
    d.colorSpaces[3].components = 3;
    expectInvalid(d, ErrorCode::kInvalidArgument, "tintTransform maps 2 → 3, needs 3 → 3");
}

TEST(ValidateColorSpace, Icc) {
    auto d = simpleData();
    d.iccProfiles.push_back({4, {1, 2, 3}});
    d.colorSpaces.push_back({ColorSpaceKind::kICC, 4, {}, kDeviceCMYK, kNone, 0});
    EXPECT_TRUE(validate(d).isOk());
    d.colorSpaces[3].components = 3;
    d.colorSpaces[3].alternate = kNone;
    expectInvalid(d, ErrorCode::kInvalidArgument, "components differ from the profile's 4");
    d.colorSpaces[3] = {ColorSpaceKind::kICC, 4, {}, kDeviceRGB, kNone, 0};
    expectInvalid(d, ErrorCode::kInvalidArgument, "alternate has a different number of components");
    d.colorSpaces[3] = {ColorSpaceKind::kICC, 4, {}, kNone, kNone, 1};
    expectInvalid(d, ErrorCode::kInvalidArgument, "iccProfile out of range");
}

TEST(ValidateIccProfile, ComponentsAndBytes) {
    auto d = simpleData();
    d.iccProfiles.push_back({2, {1}});
    expectInvalid(d, ErrorCode::kInvalidArgument, "ICC profile 0: components must be 1, 3 or 4");
    d.iccProfiles[0] = {1, {}};
    expectInvalid(d, ErrorCode::kInvalidArgument, "no profile bytes");
}

TEST(ValidateIccProfile, OutputIntentNamesAProfile) {
    auto d = simpleData();
    d.outputIntent = 0;
    expectInvalid(d, ErrorCode::kInvalidArgument, "outputIntent 0 names no ICC profile");
    d.iccProfiles.push_back({4, {1, 2, 3}});
    EXPECT_TRUE(validate(d).isOk());
    d.outputIntent = 1;
    expectInvalid(d, ErrorCode::kInvalidArgument, "(there are 1)");
}

TEST(ValidateFunction, Shape) {
    auto d = simpleData();
    d.functions.push_back(linearFunction(1, 3));
    EXPECT_TRUE(validate(d).isOk());
    auto bad = [&](auto mutate, const char* fragment) {
        auto copy = d;
        mutate(copy.functions[0]);
        expectInvalid(copy, ErrorCode::kInvalidArgument, fragment);
    };
    bad([](SampledFunction& f) { f.inputs = 0; }, "function 0: inputs must be >= 1");
    bad([](SampledFunction& f) { f.inputs = 2; }, "domain must have 2 × inputs");
    bad([](SampledFunction& f) { f.outputs = 0; }, "outputs must be >= 1");
    bad([](SampledFunction& f) { f.domain.push_back(2); }, "domain must have 2 × inputs");
    bad([](SampledFunction& f) { f.domain = {1, 0}; }, "min <= max");
    bad([](SampledFunction& f) { f.domain[1] = kNaN; }, "domain 0 must be finite");
    bad([](SampledFunction& f) { f.size = {1}; }, "size entry must be >= 2");
    bad([](SampledFunction& f) { f.size = {2, 2}; }, "one entry per input");
    bad([](SampledFunction& f) { f.samples.pop_back(); }, "expected 6 samples, got 5");
    bad([](SampledFunction& f) { f.samples[0] = kNaN; }, "samples must be finite");
}

TEST(ValidatePaint, SolidAndAlpha) {
    auto d = simpleData();
    d.paints[0].alpha = 1.5f;
    expectInvalid(d, ErrorCode::kInvalidArgument, "paint 0: alpha must be in [0, 1]");
    d = simpleData();
    d.paints[0].alpha = kNaN;
    expectInvalid(d, ErrorCode::kInvalidArgument, "alpha");
    d = simpleData();
    d.paints[0].blend = static_cast<BlendMode>(16);
    expectInvalid(d, ErrorCode::kInvalidArgument, "blend mode out of range");
    d = simpleData();
    d.paints[0].overprintMode = 2;
    expectInvalid(d, ErrorCode::kInvalidArgument, "paint 0: overprintMode must be 0 or 1");
    d = simpleData();
    d.paints[0].kind = static_cast<PaintKind>(3);
    expectInvalid(d, ErrorCode::kInvalidArgument, "kind out of range");
    d = simpleData();
    d.paints[0].space = 3;
    expectInvalid(d, ErrorCode::kInvalidArgument, "space out of range");
    d = simpleData();
    d.paints[0].firstComponent = 1; // 1 + 3 > 3 floats
    expectInvalid(d, ErrorCode::kInvalidArgument, "color components out of bounds");
    d = simpleData();
    d.paints[0].space = kDeviceCMYK;
    expectInvalid(d, ErrorCode::kInvalidArgument, "color components out of bounds");
    d = simpleData();
    d.paints[0].pattern = 0;
    expectInvalid(d, ErrorCode::kInvalidArgument, "solid paints have no shading or pattern");
}

/// simpleData() plus an axial shading 0, a colored pattern 0 on sub-list 0 and an uncolored
/// pattern 1 on the same cell.
DisplayListData withShadingAndPatterns() {
    auto d = simpleData();
    d.functions.push_back(linearFunction(1, 3));
    Shading s;
    s.function = 0;
    d.shadings.push_back(s);
    d.subLists.push_back({1, 1});
    d.commands.push_back(d.commands[0]);
    TilingPattern p;
    p.cell = 0;
    p.xStep = p.yStep = 5;
    d.patterns.push_back(p);
    p.colored = false;
    d.patterns.push_back(p);
    return d;
}

TEST(ValidatePaint, ShadingAndPatternPaints) {
    auto d = withShadingAndPatterns();
    Paint shading;
    shading.kind = PaintKind::kShading;
    shading.shading = 0;
    d.paints.push_back(shading);
    Paint colored;
    colored.kind = PaintKind::kPattern;
    colored.pattern = 0;
    colored.firstComponent = 999; // unused by a colored pattern
    d.paints.push_back(colored);
    Paint uncolored = colored;
    uncolored.pattern = 1;
    uncolored.firstComponent = 0;
    d.paints.push_back(uncolored);
    EXPECT_TRUE(validate(d).isOk());
    auto bad = [&](size_t paint, auto mutate, const char* fragment) {
        auto copy = d;
        mutate(copy.paints[paint]);
        expectInvalid(copy, ErrorCode::kInvalidArgument, fragment);
    };
    bad(
        1, [](Paint& p) { p.shading = 1; }, "paint 1: shading out of range");
    bad(
        1, [](Paint& p) { p.transform = 1; }, "transform out of range");
    bad(
        1, [](Paint& p) { p.pattern = 0; }, "shading paints have no pattern");
    bad(
        2, [](Paint& p) { p.pattern = 2; }, "paint 2: pattern out of range");
    bad(
        2, [](Paint& p) { p.shading = 0; }, "pattern paints have no shading");
    bad(
        3, [](Paint& p) { p.firstComponent = 1; }, "paint 3: color components out of bounds");
}

TEST(ValidateGroup, Fields) {
    auto d = simpleData();
    d.groups.push_back({});
    EXPECT_TRUE(validate(d).isOk());
    auto bad = [&](auto mutate, const char* fragment) {
        auto copy = d;
        mutate(copy.groups[0]);
        expectInvalid(copy, ErrorCode::kInvalidArgument, fragment);
    };
    bad([](Group& g) { g.opacity = -0.1f; }, "group 0: opacity must be in [0, 1]");
    bad([](Group& g) { g.blend = static_cast<BlendMode>(99); }, "blend mode out of range");
    bad([](Group& g) { g.softMask = 0; }, "softMask out of range");
    bad([](Group& g) { g.colorSpace = 3; }, "colorSpace out of range");
    bad([](Group& g) { g.bounds.x1 = kNaN; }, "bounds are not finite");
    bad(
        [](Group& g) {
            const unsigned char two = 2;
            std::memcpy(&g.isolated, &two, 1);
        },
        "flags corrupt");
}

TEST(ValidateSoftMask, Fields) {
    auto d = withShadingAndPatterns();
    d.functions.push_back(linearFunction(1, 1));
    d.softMasks.push_back({SoftMaskKind::kLuminosity, 0, kDeviceRGB, {0, 0, 0}, 1});
    EXPECT_TRUE(validate(d).isOk());
    auto bad = [&](auto mutate, const char* fragment) {
        auto copy = d;
        mutate(copy.softMasks[0]);
        expectInvalid(copy, ErrorCode::kInvalidArgument, fragment);
    };
    bad([](SoftMask& m) { m.kind = static_cast<SoftMaskKind>(3); },
        "soft mask 0: kind out of range");
    bad([](SoftMask& m) { m.content = kNone; }, "content sub-list out of range");
    bad([](SoftMask& m) { m.backdropSpace = 9; }, "backdropSpace out of range");
    bad([](SoftMask& m) { m.backdrop = {0}; }, "backdrop must be empty or have 3 components");
    bad([](SoftMask& m) { m.backdrop[2] = kNaN; }, "backdrop is not finite");
    bad([](SoftMask& m) { m.transfer = 5; }, "transfer out of range");
    bad([](SoftMask& m) { m.transfer = 0; }, "transfer must map 1 → 1");
}

TEST(ValidatePattern, Fields) {
    auto d = withShadingAndPatterns();
    EXPECT_TRUE(validate(d).isOk());
    auto bad = [&](auto mutate, const char* fragment) {
        auto copy = d;
        mutate(copy.patterns[0]);
        expectInvalid(copy, ErrorCode::kInvalidArgument, fragment);
    };
    bad([](TilingPattern& p) { p.cell = 1; }, "pattern 0: cell sub-list out of range");
    bad([](TilingPattern& p) { p.xStep = 0; }, "xStep and yStep must be finite and nonzero");
    bad([](TilingPattern& p) { p.yStep = kNaN; }, "xStep and yStep");
    bad([](TilingPattern& p) { p.matrix = {1, 2, 2, 4, 0, 0}; },
        "matrix must be finite and invertible");
    bad([](TilingPattern& p) { p.matrix.e = kNaN; }, "matrix");
    bad([](TilingPattern& p) { p.bbox.y0 = kNaN; }, "bbox is not finite");
}

TEST(ValidateImage, SizesAndSpace) {
    auto d = simpleData();
    d.images.push_back({2, 1, kDeviceRGB, true, false, false, std::vector<uint8_t>(8)});
    d.images.push_back({3, 2, kDeviceRGB, false, true, false, std::vector<uint8_t>(6)});
    EXPECT_TRUE(validate(d).isOk());
    auto bad = [&](size_t image, auto mutate, const char* fragment) {
        auto copy = d;
        mutate(copy.images[image]);
        expectInvalid(copy, ErrorCode::kInvalidArgument, fragment);
    };
    bad(
        0, [](Image& i) { i.width = 0; }, "image 0: width and height must be >= 1");
    bad(
        0, [](Image& i) { i.hasAlpha = false; }, "expected 6 pixel bytes, got 8");
    bad(
        0, [](Image& i) { i.space = 3; }, "space out of range");
    bad(
        1, [](Image& i) { i.pixels.push_back(0); }, "image 1: expected 6 pixel bytes, got 7");
    // A mask ignores its space.
    auto copy = d;
    copy.images[1].space = kNone;
    EXPECT_TRUE(validate(copy).isOk());
}

Image rawImage(uint32_t w, uint32_t h, uint32_t space, uint32_t bits, size_t bytes,
               bool alpha = false) {
    Image im{w, h, space, alpha, false, false, std::vector<uint8_t>(bytes)};
    im.bitsPerComponent = bits;
    return im;
}

TEST(ValidateImage, BitDepthsPackRowsToWholeBytes) {
    // Rows start on byte boundaries (PDF §8.9.5): ceil(width × samples × bits / 8) bytes each.
    const struct {
        Image image;
        size_t bytes;
    } cases[] = {
        {rawImage(3, 2, kDeviceGray, 1, 2), 2},       // 3 bits → 1 byte per row
        {rawImage(9, 1, kDeviceGray, 1, 2), 2},       // 9 bits → 2 bytes
        {rawImage(5, 2, kDeviceGray, 2, 4), 4},       // 10 bits → 2 bytes per row
        {rawImage(3, 1, kDeviceRGB, 4, 5), 5},        // 36 bits → 5 bytes
        {rawImage(1, 1, kDeviceRGB, 16, 8, true), 8}, // RGBA, 2 bytes a sample
        {rawImage(2, 3, kDeviceCMYK, 8, 24), 24},
    };
    for (const auto& c : cases) {
        auto d = simpleData();
        d.images.push_back(c.image);
        EXPECT_TRUE(validate(d).isOk())
            << c.image.width << "x" << c.image.height << " @" << c.image.bitsPerComponent;
        d.images[0].pixels.push_back(0);
        expectInvalid(d, ErrorCode::kInvalidArgument,
                      "expected " + std::to_string(c.bytes) + " pixel bytes, got " +
                          std::to_string(c.bytes + 1));
    }
    // A 1-bit stencil mask: one sample per pixel whatever hasAlpha says.
    auto d = simpleData();
    Image mask = rawImage(10, 2, kNone, 1, 4);
    mask.isMask = true;
    d.images.push_back(mask);
    EXPECT_TRUE(validate(d).isOk());
    for (uint32_t bits : {0u, 3u, 5u, 12u, 32u}) {
        auto bad = simpleData();
        bad.images.push_back(rawImage(1, 1, kDeviceGray, bits, 1));
        expectInvalid(bad, ErrorCode::kInvalidArgument,
                      "bitsPerComponent must be 1, 2, 4, 8 or 16");
    }
}

TEST(ValidateImage, DecodeArrayHasTwoValuesPerComponent) {
    auto d = simpleData();
    d.images.push_back(rawImage(1, 1, kDeviceRGB, 8, 3));
    d.images[0].decode = {1, 0, 0, 1, 0.25f, 0.75f};
    Image mask = rawImage(8, 1, kNone, 1, 1);
    mask.isMask = true;
    mask.decode = {1, 0};
    d.images.push_back(mask);
    EXPECT_TRUE(validate(d).isOk());
    auto bad = d;
    bad.images[0].decode = {1, 0};
    expectInvalid(bad, ErrorCode::kInvalidArgument,
                  "image 0: decode must be empty or have 6 values, has 2");
    bad = d;
    bad.images[1].decode = {1, 0, 0, 1};
    expectInvalid(bad, ErrorCode::kInvalidArgument,
                  "image 1: decode must be empty or have 2 values");
    bad = d;
    bad.images[0].decode[3] = kNaN;
    expectInvalid(bad, ErrorCode::kInvalidArgument, "decode is not finite");
}

TEST(ValidateImage, SoftMaskIsAPlainGrayImage) {
    auto d = simpleData();
    d.images.push_back(rawImage(2, 2, kDeviceRGB, 8, 12));
    d.images[0].softMask = 1;
    d.images.push_back(rawImage(5, 3, kDeviceGray, 4, 9)); // any size, any depth
    d.images[1].decode = {1, 0};
    EXPECT_TRUE(validate(d).isOk());
    auto bad = [&](auto mutate, const char* fragment) {
        auto copy = d;
        mutate(copy);
        expectInvalid(copy, ErrorCode::kInvalidArgument, fragment);
    };
    bad([](DisplayListData& c) { c.images[0].softMask = 2; }, "image 0: softMask out of range");
    bad([](DisplayListData& c) { c.images[0].softMask = 0; }, "softMask has a softMask of its own");
    bad([](DisplayListData& c) { c.images[1].softMask = 0; }, "softMask has a softMask of its own");
    bad([](DisplayListData& c) { c.images[1] = rawImage(1, 1, kDeviceRGB, 8, 3); },
        "softMask must be a DeviceGray image");
    bad([](DisplayListData& c) { c.images[1] = rawImage(1, 1, kDeviceGray, 8, 2, true); },
        "softMask has an alpha channel");
    bad([](DisplayListData& c) { c.images[1].isMask = true; }, "softMask is a stencil mask");
    bad(
        [](DisplayListData& c) {
            c.images[0] = rawImage(8, 1, kNone, 1, 1);
            c.images[0].isMask = true;
            c.images[0].softMask = 1;
        },
        "a stencil mask has no softMask");
    // A DeviceGray-kind space other than id 0 is gray too; a 1-component separation is not.
    auto gray = d;
    gray.colorSpaces.push_back({ColorSpaceKind::kGray, 1});
    gray.images[1].space = 3;
    EXPECT_TRUE(validate(gray).isOk());
    auto spot = withSeparation();
    spot.images = d.images;
    spot.images[1].space = 3;
    expectInvalid(spot, ErrorCode::kInvalidArgument, "softMask must be a DeviceGray image");
}

TEST(ValidateImage, EncodingInRange) {
    auto d = simpleData();
    d.images.push_back(rawImage(1, 1, kDeviceGray, 8, 1));
    d.images[0].encoding = static_cast<ImageEncoding>(kImageEncodingCount);
    expectInvalid(d, ErrorCode::kInvalidArgument, "image 0: encoding out of range");
}

// --- shadings --------------------------------------------------------------------------------

DisplayListData withShading(Shading s) {
    auto d = simpleData();
    d.functions.push_back(linearFunction(1, 3));
    d.functions.push_back(linearFunction(2, 3));
    d.shadings.push_back(std::move(s));
    return d;
}

Shading shading(ShadingKind kind, uint32_t function, std::vector<Point> points = {},
                std::vector<float> colors = {}) {
    Shading s;
    s.kind = kind;
    s.function = function;
    s.meshPoints = std::move(points);
    s.meshColors = std::move(colors);
    return s;
}

TEST(ValidateShading, FunctionKinds) {
    EXPECT_TRUE(validate(withShading(shading(ShadingKind::kAxial, 0))).isOk());
    EXPECT_TRUE(validate(withShading(shading(ShadingKind::kFunction, 1))).isOk());
    expectInvalid(withShading(shading(ShadingKind::kAxial, kNone)), ErrorCode::kInvalidArgument,
                  "shading 0: function, axial and radial shadings need a function");
    expectInvalid(withShading(shading(ShadingKind::kFunction, 0)), ErrorCode::kInvalidArgument,
                  "function maps 1 → 3, needs 2 → 3");
    expectInvalid(withShading(shading(ShadingKind::kRadial, 1)), ErrorCode::kInvalidArgument,
                  "function maps 2 → 3, needs 1 → 3");
    Shading gray = shading(ShadingKind::kAxial, 0);
    gray.space = kDeviceGray;
    expectInvalid(withShading(gray), ErrorCode::kInvalidArgument, "needs 1 → 1");
    expectInvalid(withShading(shading(ShadingKind::kAxial, 7)), ErrorCode::kInvalidArgument,
                  "function out of range");
    expectInvalid(withShading(shading(static_cast<ShadingKind>(0), 0)), ErrorCode::kInvalidArgument,
                  "kind out of range");
    expectInvalid(withShading(shading(static_cast<ShadingKind>(8), 0)), ErrorCode::kInvalidArgument,
                  "kind out of range");
}

TEST(ValidateShading, Geometry) {
    Shading radial = shading(ShadingKind::kRadial, 0);
    radial.coords = {0, 0, -1, 0, 0, 5};
    expectInvalid(withShading(radial), ErrorCode::kInvalidArgument, "radii must be >= 0");
    Shading axial = shading(ShadingKind::kAxial, 0);
    axial.coords[3] = kNaN;
    expectInvalid(withShading(axial), ErrorCode::kInvalidArgument, "coords must be finite");
    axial = shading(ShadingKind::kAxial, 0);
    axial.domain[1] = kNaN;
    expectInvalid(withShading(axial), ErrorCode::kInvalidArgument, "domain must be finite");
    axial = shading(ShadingKind::kAxial, 0);
    axial.functionMatrix.a = kNaN;
    expectInvalid(withShading(axial), ErrorCode::kInvalidArgument, "functionMatrix");
    axial = shading(ShadingKind::kAxial, 0);
    axial.background = {1, 1};
    expectInvalid(withShading(axial), ErrorCode::kInvalidArgument,
                  "background must be empty or have 3");
    axial.background = {1, 1, 1};
    EXPECT_TRUE(validate(withShading(axial)).isOk());
    axial.meshPoints = {{0, 0}};
    expectInvalid(withShading(axial), ErrorCode::kInvalidArgument, "only mesh shadings");
    axial = shading(ShadingKind::kAxial, 0);
    axial.space = 3;
    expectInvalid(withShading(axial), ErrorCode::kInvalidArgument, "space out of range");
}

std::vector<Point> points(size_t n) { return std::vector<Point>(n, Point{1, 2}); }

TEST(ValidateShading, Meshes) {
    using K = ShadingKind;
    EXPECT_TRUE(validate(withShading(shading(K::kFreeFormTriangles, kNone, points(6),
                                             std::vector<float>(18))))
                    .isOk());
    EXPECT_TRUE(
        validate(withShading(shading(K::kFreeFormTriangles, 0, points(3), std::vector<float>(3))))
            .isOk());
    expectInvalid(
        withShading(shading(K::kFreeFormTriangles, kNone, points(4), std::vector<float>(12))),
        ErrorCode::kInvalidArgument, "free-form mesh needs 3");
    expectInvalid(withShading(shading(K::kFreeFormTriangles, kNone)), ErrorCode::kInvalidArgument,
                  "free-form mesh needs 3");
    expectInvalid(
        withShading(shading(K::kFreeFormTriangles, kNone, points(3), std::vector<float>(3))),
        ErrorCode::kInvalidArgument, "expected 9 mesh colors, got 3");
    Shading lattice = shading(K::kLatticeTriangles, 0, points(6), std::vector<float>(6));
    lattice.verticesPerRow = 3;
    EXPECT_TRUE(validate(withShading(lattice)).isOk());
    lattice.verticesPerRow = 6; // one row only
    expectInvalid(withShading(lattice), ErrorCode::kInvalidArgument, "at least 2 full rows");
    lattice.verticesPerRow = 4;
    expectInvalid(withShading(lattice), ErrorCode::kInvalidArgument, "at least 2 full rows");
    lattice.verticesPerRow = 1;
    expectInvalid(withShading(lattice), ErrorCode::kInvalidArgument, "verticesPerRow must be >= 2");
    Shading coons = shading(K::kCoonsPatch, kNone, points(24), std::vector<float>(24));
    EXPECT_TRUE(validate(withShading(coons)).isOk());
    coons.verticesPerRow = 2;
    expectInvalid(withShading(coons), ErrorCode::kInvalidArgument, "verticesPerRow is for lattice");
    expectInvalid(withShading(shading(K::kCoonsPatch, kNone, points(16), std::vector<float>(12))),
                  ErrorCode::kInvalidArgument, "patch mesh needs 12");
    EXPECT_TRUE(
        validate(withShading(shading(K::kTensorPatch, 0, points(16), std::vector<float>(4))))
            .isOk());
    expectInvalid(withShading(shading(K::kTensorPatch, 0, points(16), std::vector<float>(12))),
                  ErrorCode::kInvalidArgument, "expected 4 mesh colors, got 12");
    expectInvalid(withShading(shading(K::kTensorPatch, 0, points(12), std::vector<float>(4))),
                  ErrorCode::kInvalidArgument, "patch mesh needs 16");
    Shading nan = shading(K::kFreeFormTriangles, 0, points(3), std::vector<float>(3));
    nan.meshPoints[1].x = kNaN;
    expectInvalid(withShading(nan), ErrorCode::kInvalidArgument, "mesh points must be finite");
    nan = shading(K::kFreeFormTriangles, 0, points(3), std::vector<float>(3));
    nan.meshColors[2] = kNaN;
    expectInvalid(withShading(nan), ErrorCode::kInvalidArgument, "mesh colors must be finite");
}

} // namespace
} // namespace tessera::dl
