#include "sample_lists.h"

#include <cstdlib>
#include <tuple>

namespace tessera::dl::testing {

DisplayListData simpleData() {
    DisplayListBuilder b({0, 0, 100, 100});
    const uint32_t path = b.addPath(PathBuilder().rect(10, 10, 10, 10));
    const float red[] = {1, 0, 0};
    const uint32_t paint = b.addSolidPaint(kDeviceRGB, red);
    b.fillPath(path, 0, FillRule::kNonZero, paint);
    auto list = b.build();
    EXPECT_TRUE(list.isOk()) << list.status().toString();
    return list->data();
}

DisplayList mustValidate(DisplayListData data, const Limits& limits) {
    auto list = validate(std::move(data), limits);
    EXPECT_TRUE(list.isOk()) << list.status().toString();
    if (!list.isOk()) std::abort(); // later statements would use the value
    return std::move(list).value();
}

void expectInvalid(DisplayListData data, ErrorCode code, const std::string& fragment,
                   const Limits& limits) {
    auto list = validate(std::move(data), limits);
    ASSERT_FALSE(list.isOk()) << "expected " << errorCodeName(code) << " containing '" << fragment
                              << "'";
    EXPECT_EQ(list.status().code(), code) << list.status().toString();
    EXPECT_NE(list.status().message().find(fragment), std::string::npos)
        << "message: " << list.status().message() << "\nexpected fragment: " << fragment;
}

SampledFunction linearFunction(uint32_t inputs, uint32_t outputs) {
    SampledFunction f;
    f.inputs = inputs;
    f.outputs = outputs;
    size_t points = 1;
    for (uint32_t i = 0; i < inputs; ++i) {
        f.domain.push_back(0.0f);
        f.domain.push_back(1.0f);
        f.size.push_back(2);
        points *= 2;
    }
    for (size_t i = 0; i < points * outputs; ++i)
        f.samples.push_back(float(i % 7) / 7.0f);
    return f;
}

namespace {

struct Ids {
    uint32_t fnSep, fnDevN, fnAxial, fnFunction, fnTransfer;
    uint32_t separation, deviceN, icc, separationOverIcc;
    uint32_t maskContent, coloredCell, uncoloredCell;
};

void addColor(DisplayListBuilder& b, Ids& ids) {
    ids.fnSep = b.addFunction(linearFunction(1, 4));
    ids.fnDevN = b.addFunction(linearFunction(2, 3));
    ids.fnAxial = b.addFunction(linearFunction(1, 3));
    ids.fnFunction = b.addFunction(linearFunction(2, 3));
    SampledFunction transfer = linearFunction(1, 1);
    transfer.domain = {-0.5f, 2.0f};
    ids.fnTransfer = b.addFunction(transfer);
    const uint32_t profile = b.addIccProfile({3, {0x00, 0x01, 0x02, 0xfe, 0xff}});
    b.setOutputIntent(profile);
    ids.separation = b.addColorSpace(
        {ColorSpaceKind::kSeparation, 1, {"PANTONE 123 C"}, kDeviceCMYK, ids.fnSep, kNone});
    ids.deviceN = b.addColorSpace(
        {ColorSpaceKind::kDeviceN, 2, {"Grün \"x\"", "\xff\xfe"}, kDeviceRGB, ids.fnDevN, kNone});
    ids.icc = b.addColorSpace({ColorSpaceKind::kICC, 3, {}, kDeviceRGB, kNone, profile});
    ids.separationOverIcc =
        b.addColorSpace({ColorSpaceKind::kSeparation, 1, {"All"}, ids.icc, ids.fnAxial, kNone});
}

void addSubLists(DisplayListBuilder& b, Ids& ids) {
    const uint32_t square = b.addPath(PathBuilder().rect(0, 0, 5, 5));
    const float gray[] = {0.25f};
    const uint32_t grayPaint = b.addSolidPaint(kDeviceGray, gray);
    ids.maskContent = b.beginSubList();
    b.fillPath(square, 0, FillRule::kNonZero, grayPaint);
    b.endSubList();
    ids.coloredCell = b.beginSubList();
    b.fillPath(square, b.addTransform(Affine::translate(1, 1)), FillRule::kEvenOdd, grayPaint);
    b.endSubList();
    ids.uncoloredCell = b.beginSubList();
    b.pushClipPath(square, 0, FillRule::kNonZero);
    b.fillPath(square, 0, FillRule::kNonZero, grayPaint);
    b.popClip();
    b.endSubList();
}

Shading baseShading(ShadingKind kind, uint32_t function) {
    Shading s;
    s.kind = kind;
    s.space = kDeviceRGB;
    s.function = function;
    return s;
}

std::vector<uint32_t> addShadings(DisplayListBuilder& b, const Ids& ids) {
    std::vector<Shading> all;
    Shading fn = baseShading(ShadingKind::kFunction, ids.fnFunction);
    fn.domain = {0, 2, -1, 1};
    fn.functionMatrix = {2, 0, 0, 2, 10, 10};
    all.push_back(fn);
    Shading axial = baseShading(ShadingKind::kAxial, ids.fnAxial);
    axial.coords = {0, 0, 100, 0, 0, 0};
    axial.extend = {true, false};
    axial.domain = {0.25f, 0.75f, 0, 1};
    all.push_back(axial);
    Shading radial = baseShading(ShadingKind::kRadial, ids.fnAxial);
    radial.coords = {50, 50, 0, 50, 50, 40.5f};
    radial.extend = {true, true};
    radial.background = {0.1f, 0.2f, 0.3f};
    radial.bbox = {0, 0, 100, 100};
    all.push_back(radial);
    Shading freeForm = baseShading(ShadingKind::kFreeFormTriangles, kNone);
    freeForm.meshPoints = {{0, 0}, {10, 0}, {0, 10}};
    freeForm.meshColors = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    all.push_back(freeForm);
    Shading lattice = baseShading(ShadingKind::kLatticeTriangles, ids.fnAxial);
    lattice.verticesPerRow = 2;
    lattice.meshPoints = {{0, 0}, {10, 0}, {0, 10}, {10, 10}};
    lattice.meshColors = {0, 0.25f, 0.5f, 1};
    all.push_back(lattice);
    Shading coons = baseShading(ShadingKind::kCoonsPatch, kNone);
    for (int i = 0; i < 12; ++i)
        coons.meshPoints.push_back({float(i), float(i * i) / 3.0f});
    for (int i = 0; i < 12; ++i)
        coons.meshColors.push_back(float(i) / 11.0f);
    all.push_back(coons);
    Shading tensor = baseShading(ShadingKind::kTensorPatch, ids.fnAxial);
    for (int i = 0; i < 16; ++i)
        tensor.meshPoints.push_back({float(i) * 0.1f, -float(i)});
    tensor.meshColors = {0, 0.5f, 0.75f, 1};
    all.push_back(tensor);
    std::vector<uint32_t> paints;
    const uint32_t transform = b.addTransform(Affine::scale(2, 3));
    for (Shading& s : all) {
        Paint p;
        p.kind = PaintKind::kShading;
        p.shading = b.addShading(std::move(s));
        p.transform = transform;
        paints.push_back(b.addPaint(p));
    }
    return paints;
}

std::vector<uint8_t> bytes(size_t n) {
    std::vector<uint8_t> v(n);
    for (size_t i = 0; i < n; ++i)
        v[i] = static_cast<uint8_t>(i * 37 + 5);
    return v;
}

void addPatternFills(DisplayListBuilder& b, const Ids& ids, uint32_t path) {
    TilingPattern colored;
    colored.cell = ids.coloredCell;
    colored.bbox = {0, 0, 10, 10};
    colored.xStep = 10;
    colored.yStep = -12.5f;
    colored.matrix = {1, 0.5f, 0, 1, 3, 4};
    Paint coloredPaint;
    coloredPaint.kind = PaintKind::kPattern;
    coloredPaint.pattern = b.addPattern(colored);
    b.fillPath(path, 0, FillRule::kNonZero, b.addPaint(coloredPaint));
    TilingPattern uncolored = colored;
    uncolored.cell = ids.uncoloredCell;
    uncolored.colored = false;
    Paint uncoloredPaint;
    uncoloredPaint.kind = PaintKind::kPattern;
    uncoloredPaint.pattern = b.addPattern(uncolored);
    uncoloredPaint.space = ids.separation;
    const float tint[] = {0.6f};
    b.fillPath(path, 0, FillRule::kEvenOdd, b.addPaint(uncoloredPaint, tint));
}

/// A 2 × 1 8-bit gray PNG, samples 0 and 128 (written by hand: IHDR, one zlib IDAT, IEND).
const std::vector<uint8_t> kGrayPng = {
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48,
    0x44, 0x52, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x01, 0x08, 0x00, 0x00, 0x00,
    0x00, 0xd1, 0x49, 0x20, 0x56, 0x00, 0x00, 0x00, 0x0b, 0x49, 0x44, 0x41, 0x54, 0x78,
    0xda, 0x63, 0x60, 0x68, 0x00, 0x00, 0x00, 0x83, 0x00, 0x81, 0x14, 0x6b, 0x9b, 0x43,
    0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};

void addImages(DisplayListBuilder& b, uint32_t paint) {
    const uint32_t place = b.addTransform({20, 0, 0, 20, 5, 5});
    b.drawImage(b.addImage({2, 2, kDeviceRGB, true, false, false, bytes(16)}), place);
    b.drawImage(b.addImage({1, 3, kDeviceGray, false, false, true, bytes(3)}), place, paint);
    b.drawImageMask(b.addImage({3, 1, kDeviceRGB, false, true, false, {0, 255, 128}}), place,
                    paint);
    // Bit depths, Decode arrays, an encoded file and a soft mask (every Image field set).
    b.drawImageMask(b.addImage({3, 1, kDeviceGray, false, true, false, {0xA0}, 1, {1, 0}}), place,
                    paint);
    b.drawImage(
        b.addImage({1, 1, kDeviceGray, false, false, false, {0x12, 0x34}, 16, {0.2f, 0.8f}}),
        place);
    b.drawImage(b.addImage({5, 2, kDeviceGray, false, false, false, bytes(4), 2}), place);
    b.drawImage(b.addImage({1, 1, kDeviceRGB, true, false, false, {0x1f, 0x8c}, 4}), place);
    Image png{2, 1, kDeviceGray, false, false, false, kGrayPng};
    png.encoding = ImageEncoding::kPng;
    png.decode = {1, 0};
    const uint32_t softMask = b.addImage(std::move(png));
    Image masked{2, 2, kDeviceRGB, false, false, true, bytes(12)};
    masked.softMask = softMask;
    b.drawImage(b.addImage(std::move(masked)), place, paint);
}

} // namespace

DisplayListData everythingData() {
    DisplayListBuilder b({0, 0, 200, 100.5f});
    Ids ids{};
    addColor(b, ids);
    addSubLists(b, ids);
    const uint32_t rect = b.addPath(PathBuilder().rect(1, 2, 30, 40));
    const uint32_t curvy = b.addPath(PathBuilder()
                                         .ellipse(50, 50, 20, 10)
                                         .moveTo(0, 0)
                                         .quadTo(1, 2, 3, 4)
                                         .lineTo(-0.0f, 1e-7f)
                                         .close());
    const uint32_t empty = b.addPath(PathBuilder());
    const float dashes[] = {4, 2, 0.5f};
    StrokeStyle dashed{3.5f, LineJoin::kRound, LineCap::kSquare, 4, 0, 0, 1.25f};
    const uint32_t dashedStroke = b.addStroke(dashed, dashes);
    const uint32_t hairline = b.addStroke({0, LineJoin::kBevel, LineCap::kRound, 1, 0, 0, 0});
    const float red[] = {1, 0, 0}, tint[] = {0.3f}, twoInks[] = {0.1f, 0.9f},
                cmyk[] = {0, 0.1f, 0.2f, 1};
    const uint32_t redPaint = b.addSolidPaint(kDeviceRGB, red);
    const uint32_t spotPaint = b.addSolidPaint(ids.separation, tint, 0.5f, BlendMode::kMultiply);
    const uint32_t devNPaint = b.addSolidPaint(ids.deviceN, twoInks, 1, BlendMode::kHue);
    const uint32_t cmykPaint = b.addSolidPaint(kDeviceCMYK, cmyk, 0.25f, BlendMode::kLuminosity);
    const uint32_t iccPaint = b.addSolidPaint(ids.icc, red, 1, BlendMode::kColorDodge);
    const uint32_t overIcc = b.addSolidPaint(ids.separationOverIcc, tint);
    {
        // An overprinting fill with OPM 1, and a page painted on paper: both round-trip.
        Paint overprinting;
        overprinting.space = kDeviceCMYK;
        overprinting.overprint = true;
        overprinting.overprintMode = 1;
        b.addPaint(overprinting, cmyk);
        // An aliased fill (SVG shape-rendering crispEdges).
        Paint aliased;
        aliased.antialias = false;
        b.addPaint(aliased, red);
        b.setPaperBackdrop(true);
    }
    const std::vector<uint32_t> shadingPaints = addShadings(b, ids);
    SoftMask mask{SoftMaskKind::kLuminosity, ids.maskContent, kDeviceGray, {0.5f}, ids.fnTransfer};
    const uint32_t maskId = b.addSoftMask(mask);
    const uint32_t alphaMask =
        b.addSoftMask({SoftMaskKind::kAlpha, ids.maskContent, kDeviceRGB, {}, kNone});
    // CSS Masking's luminance (SVG masks) round-trips beside PDF's luminosity.
    b.addSoftMask({SoftMaskKind::kLuminance, ids.maskContent, kDeviceGray, {}, kNone});
    const uint32_t fancy =
        b.addGroup({true, true, BlendMode::kScreen, 0.75f, maskId, kDeviceRGB, {0, 0, 50, 50}});
    const uint32_t plain = b.addGroup({});
    const uint32_t masked =
        b.addGroup({false, false, BlendMode::kNormal, 1, alphaMask, ids.icc, {}});

    const uint32_t moved = b.addTransform(Affine::translate(5, -7.25f));
    b.fillPath(rect, moved, FillRule::kNonZero, redPaint);
    b.strokePath(curvy, 0, dashedStroke, spotPaint);
    b.strokePath(rect, moved, hairline, devNPaint);
    b.pushClipPath(rect, 0, FillRule::kEvenOdd);
    b.pushClipStroke(curvy, moved, dashedStroke);
    b.fillPath(empty, 0, FillRule::kNonZero, cmykPaint);
    b.popClip();
    b.popClip();
    b.beginGroup(fancy);
    b.beginGroup(plain);
    addImages(b, iccPaint);
    for (uint32_t p : shadingPaints)
        b.fillShading(p);
    b.endGroup();
    b.endGroup();
    b.beginGroup(masked);
    b.fillPath(rect, 0, FillRule::kNonZero, overIcc);
    addPatternFills(b, ids, rect);
    b.endGroup();
    auto list = b.build();
    EXPECT_TRUE(list.isOk()) << list.status().toString();
    if (!list.isOk()) std::abort();
    return list->data();
}

// ---------------------------------------------------------------------------------------------
// Field-by-field comparison

namespace {

auto tie(const Command& c) {
    return std::tie(c.tag, c.fillRule, c.path, c.transform, c.paint, c.stroke, c.resource);
}
auto tie(const SubList& s) { return std::tie(s.firstCommand, s.commandCount); }
auto tie(const PathRange& p) {
    return std::tie(p.firstVerb, p.verbCount, p.firstPoint, p.pointCount);
}
auto tie(const Paint& p) {
    return std::tie(p.kind, p.blend, p.alpha, p.space, p.firstComponent, p.shading, p.pattern,
                    p.transform, p.overprint, p.overprintMode, p.antialias);
}
auto tie(const StrokeStyle& s) {
    return std::tie(s.width, s.join, s.cap, s.miterLimit, s.firstDash, s.dashCount, s.dashPhase);
}
auto tie(const Group& g) {
    return std::tie(g.isolated, g.knockout, g.blend, g.opacity, g.softMask, g.colorSpace, g.bounds);
}
auto tie(const ColorSpace& c) {
    return std::tie(c.kind, c.components, c.colorants, c.alternate, c.tintTransform, c.iccProfile);
}
auto tie(const SampledFunction& f) {
    return std::tie(f.inputs, f.outputs, f.domain, f.size, f.samples);
}
auto tie(const IccProfile& p) { return std::tie(p.components, p.bytes); }
auto tie(const SoftMask& m) {
    return std::tie(m.kind, m.content, m.backdropSpace, m.backdrop, m.transfer);
}
auto tie(const Image& i) {
    return std::tie(i.width, i.height, i.space, i.hasAlpha, i.isMask, i.interpolate, i.pixels,
                    i.bitsPerComponent, i.decode, i.encoding, i.softMask);
}
auto tie(const Shading& s) {
    return std::tie(s.kind, s.space, s.coords, s.domain, s.extend, s.functionMatrix, s.function,
                    s.meshPoints, s.meshColors, s.verticesPerRow, s.background, s.bbox);
}
auto tie(const TilingPattern& p) {
    return std::tie(p.cell, p.bbox, p.xStep, p.yStep, p.matrix, p.colored);
}

template <typename T> bool sameRecord(const T& a, const T& b) { return tie(a) == tie(b); }
template <typename T>
bool sameRecord(const T& a, const T& b) requires std::is_arithmetic_v<T> || std::is_enum_v<T> {
    return a == b;
}
bool sameRecord(const Point& a, const Point& b) { return a == b; }
bool sameRecord(const Affine& a, const Affine& b) { return a == b; }

template <typename T>
void expectSameArray(const char* name, const std::vector<T>& a, const std::vector<T>& b) {
    ASSERT_EQ(a.size(), b.size()) << name;
    for (size_t i = 0; i < a.size(); ++i)
        EXPECT_TRUE(sameRecord(a[i], b[i])) << name << "[" << i << "]";
}

} // namespace

void expectSameData(const DisplayListData& a, const DisplayListData& b) {
    EXPECT_EQ(a.page, b.page);
    EXPECT_EQ(a.outputIntent, b.outputIntent);
    EXPECT_EQ(a.paperBackdrop, b.paperBackdrop);
    EXPECT_TRUE(sameRecord(a.main, b.main)) << "main";
    expectSameArray("commands", a.commands, b.commands);
    expectSameArray("subLists", a.subLists, b.subLists);
    expectSameArray("verbs", a.verbs, b.verbs);
    expectSameArray("points", a.points, b.points);
    expectSameArray("paths", a.paths, b.paths);
    expectSameArray("transforms", a.transforms, b.transforms);
    expectSameArray("floats", a.floats, b.floats);
    expectSameArray("paints", a.paints, b.paints);
    expectSameArray("strokes", a.strokes, b.strokes);
    expectSameArray("groups", a.groups, b.groups);
    expectSameArray("colorSpaces", a.colorSpaces, b.colorSpaces);
    expectSameArray("functions", a.functions, b.functions);
    expectSameArray("iccProfiles", a.iccProfiles, b.iccProfiles);
    expectSameArray("softMasks", a.softMasks, b.softMasks);
    expectSameArray("images", a.images, b.images);
    expectSameArray("shadings", a.shadings, b.shadings);
    expectSameArray("patterns", a.patterns, b.patterns);
}

} // namespace tessera::dl::testing
