#pragma once
/// \file
/// The vocabulary of the display list: enums and the plain records commands point at.
///
/// Everything here is a plain value type. Records refer to each other by 32-bit index into the
/// arrays of `DisplayListData` (see display_list.h); `kNone` means "no reference". Indices are
/// only guaranteed in range once a `DisplayList` has been validated.

#include "tessera/dl/geometry.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace tessera::dl {

/// "No reference" for every index field.
inline constexpr uint32_t kNone = 0xFFFFFFFFu;

// ---------------------------------------------------------------------------------------------
// Paths

/// Path verbs. Each consumes verbPointCount() points from the path's point array.
enum class Verb : uint8_t {
    kMoveTo = 0,  ///< 1 point: starts a new subpath
    kLineTo = 1,  ///< 1 point
    kQuadTo = 2,  ///< 2 points: control, end
    kCubicTo = 3, ///< 3 points: control 1, control 2, end
    kClose = 4,   ///< 0 points: line back to the subpath's start, ends the subpath
};

constexpr int verbPointCount(Verb v) {
    switch (v) {
    case Verb::kMoveTo:
    case Verb::kLineTo: return 1;
    case Verb::kQuadTo: return 2;
    case Verb::kCubicTo: return 3;
    case Verb::kClose: return 0;
    }
    return 0;
}

/// A path: a range of verbs and a range of points in the display list's shared arrays.
/// Invariant after validation: the first verb is kMoveTo, and the points consumed by the verbs
/// equal pointCount exactly; all coordinates are finite.
struct PathRange {
    uint32_t firstVerb = 0, verbCount = 0;
    uint32_t firstPoint = 0, pointCount = 0;
};

enum class FillRule : uint8_t { kNonZero = 0, kEvenOdd = 1 };
enum class LineJoin : uint8_t { kMiter = 0, kRound = 1, kBevel = 2 };
enum class LineCap : uint8_t { kButt = 0, kRound = 1, kSquare = 2 };

/// Stroke parameters, in the user space of the command that uses them.
/// Width 0 means the thinnest line the device can draw (one device pixel), as in PDF §8.4.3.2.
/// Dashes: `dashCount` lengths starting at `firstDash` in DisplayListData::floats, alternating on
/// and off; an odd count repeats the array (PDF §8.4.3.6). Zero dashes = solid.
struct StrokeStyle {
    float width = 1.0f;
    LineJoin join = LineJoin::kMiter;
    LineCap cap = LineCap::kButt;
    float miterLimit = 10.0f;
    uint32_t firstDash = 0, dashCount = 0;
    float dashPhase = 0.0f;
};

// ---------------------------------------------------------------------------------------------
// Color

enum class ColorSpaceKind : uint8_t {
    kGray = 0,
    kRGB = 1,
    kCMYK = 2,
    kSeparation = 3, ///< one named colorant; `alternate` + `tintTransform` give its appearance
    kDeviceN = 4,    ///< n named colorants; same fallback as Separation
    kICC = 5,        ///< ICC-based; `iccProfile` holds the profile, `alternate` a device space
};

/// Ids of the three device spaces every display list holds at these indices.
inline constexpr uint32_t kDeviceGray = 0;
inline constexpr uint32_t kDeviceRGB = 1;
inline constexpr uint32_t kDeviceCMYK = 2;

struct ColorSpace {
    ColorSpaceKind kind = ColorSpaceKind::kRGB;
    uint32_t components = 3;
    /// Separation: one name; DeviceN: `components` names. "All" and "None" are PDF's specials.
    std::vector<std::string> colorants;
    uint32_t alternate = kNone;     ///< Separation, DeviceN, ICC: a color space id
    uint32_t tintTransform = kNone; ///< Separation, DeviceN: function id, components → alternate
    uint32_t iccProfile = kNone;    ///< ICC: profile id
};

/// A sampled function (PDF type 0), the one function form the display list carries; importers
/// sample analytic functions. Input i is clamped to [domain[2i], domain[2i+1]] and mapped onto
/// `size[i]` samples; outputs are multilinear interpolations of `samples`, stored with the first
/// input varying fastest and `outputs` values per sample point.
struct SampledFunction {
    uint32_t inputs = 1, outputs = 1;
    std::vector<float> domain;  ///< 2 × inputs
    std::vector<uint32_t> size; ///< inputs; each >= 2
    std::vector<float> samples; ///< product(size) × outputs
};

struct IccProfile {
    uint32_t components = 3;
    std::vector<uint8_t> bytes;
};

// ---------------------------------------------------------------------------------------------
// Paints and compositing

/// PDF 32000-1:2008 §11.3.5 blend modes, in the order of Tables 136 and 137.
enum class BlendMode : uint8_t {
    kNormal,
    kMultiply,
    kScreen,
    kOverlay,
    kDarken,
    kLighten,
    kColorDodge,
    kColorBurn,
    kHardLight,
    kSoftLight,
    kDifference,
    kExclusion,
    kHue,
    kSaturation,
    kColor,
    kLuminosity, // non-separable (§11.3.5.3)
};
inline constexpr int kBlendModeCount = 16;

enum class PaintKind : uint8_t {
    kSolid = 0,   ///< color `space` with components at `firstComponent` in floats
    kShading = 1, ///< shading pattern: `shading` through `transform` (shading → page space)
    kPattern = 2, ///< tiling pattern `pattern`; uncolored patterns also use the solid color
};

/// How a fill, stroke or image mask is painted. `alpha` is the constant opacity (PDF CA/ca) and
/// `blend` the blend mode of the graphics state, both applied per object (§11.3.5, §11.6.4.4).
struct Paint {
    PaintKind kind = PaintKind::kSolid;
    BlendMode blend = BlendMode::kNormal;
    float alpha = 1.0f;
    uint32_t space = kDeviceRGB;
    uint32_t firstComponent = 0; ///< ColorSpace::components floats in DisplayListData::floats
    uint32_t shading = kNone;
    uint32_t pattern = kNone;
    uint32_t transform = 0; ///< kShading: shading space → page space
    /// Overprint (PDF 32000-1:2008 §11.7.4; OP for strokes, op for fills): in NChannel output
    /// the ink channels this paint's color space does not name keep what is under them.
    bool overprint = false;
    /// OPM (§11.7.4.4, 0 or 1): with 1 a DeviceCMYK component of 0 also leaves its channel.
    uint8_t overprintMode = 0;
    /// False: the fill or stroke is drawn aliased, a pixel covered or not by its centre (SVG
    /// shape-rendering crispEdges / optimizeSpeed); the render's own antialias option still
    /// turns antialiasing off for everything.
    bool antialias = true;
};

/// A transparency group (PDF §11.4, §11.6.6). `softMask` applies to the group's result.
struct Group {
    bool isolated = false;
    bool knockout = false;
    BlendMode blend = BlendMode::kNormal;
    float opacity = 1.0f;
    uint32_t softMask = kNone;
    uint32_t colorSpace = kNone; ///< blending space; kNone = the parent's
    Rect bounds = {};            ///< page space; empty = unbounded
};

/// kLuminosity: PDF's (§11.6.5.2), Y = 0.30 R + 0.59 G + 0.11 B of the content over the
/// backdrop; kLuminance: CSS Masking §7.2's for SVG masks, Y = 0.2125 R + 0.7154 G + 0.0721 B.
enum class SoftMaskKind : uint8_t { kAlpha = 0, kLuminosity = 1, kLuminance = 2 };

/// A soft mask (PDF §11.6.5.2): the sub-list `content` is rendered as a group over `backdrop`
/// (luminosity masks only) and reduced to one channel, optionally through `transfer`.
/// The content's commands are in page space.
struct SoftMask {
    SoftMaskKind kind = SoftMaskKind::kAlpha;
    uint32_t content = kNone; ///< sub-list id
    uint32_t backdropSpace = kDeviceGray;
    std::vector<float> backdrop; ///< components of backdropSpace; empty = black
    uint32_t transfer = kNone;   ///< function id, 1 in → 1 out; kNone = identity
};

// ---------------------------------------------------------------------------------------------
// Images, shadings, patterns

/// How an image's `pixels` are stored.
enum class ImageEncoding : uint8_t {
    kRaw = 0,  ///< packed samples as described on Image
    kPng = 1,  ///< a PNG file (decoded by OpenImageIO)
    kJpeg = 2, ///< a JPEG/JFIF file, gray, RGB or CMYK
    kTiff = 3, ///< a TIFF file, gray, RGB or CMYK (separated), 8 or 16 bit
};
inline constexpr int kImageEncodingCount = 4;

/// A sampled image (PDF §8.9). Image space is the unit square: row 0 maps to y = 1, column 0 to
/// x = 0 (PDF §8.3.24).
///
/// Raw samples (`encoding` kRaw): rows top to bottom, each row starting on a byte boundary;
/// within a row, pixels left to right, each pixel its color components then, when `hasAlpha`,
/// one straight (not premultiplied) alpha sample, all of `bitsPerComponent` bits (1, 2, 4, 8 or
/// 16), packed most significant bit first; 16-bit samples are big-endian (PDF §8.9.5). A row
/// holds ceil(width × samples per pixel × bitsPerComponent / 8) bytes.
///
/// Encoded (kPng, kJpeg, kTiff): `pixels` holds the file, `bitsPerComponent` stays 8, and
/// width, height, the number of color components and hasAlpha must equal what the file decodes
/// to (gray → 1, RGB → 3, CMYK JPEG/TIFF → 4; an alpha channel → hasAlpha). The validator reads
/// the file's header only; pixels are decoded when an image is drawn.
///
/// A stencil mask (`isMask`) has one component and no color space: the decoded value is the
/// coverage, 1 = paint with the fill color, 0 = leave (so Decode [1 0] paints where samples are
/// 0, like a PDF /ImageMask with the default Decode).
struct Image {
    uint32_t width = 0, height = 0;
    uint32_t space = kDeviceRGB; ///< ignored when isMask
    bool hasAlpha = false;       ///< an alpha sample follows the color components of each pixel
    bool isMask = false;
    bool interpolate = false;
    std::vector<uint8_t> pixels;
    uint32_t bitsPerComponent = 8; ///< raw samples: 1, 2, 4, 8 or 16 bits; alpha has the same
    /// PDF Decode array (§8.9.5.2): empty = [0 1] for every component, else 2 × components
    /// values (1 pair for a mask). Sample s of n bits maps to Dmin + s × (Dmax − Dmin) / (2ⁿ − 1);
    /// encoded images map their normalized samples the same way. Alpha is never decoded.
    std::vector<float> decode;
    ImageEncoding encoding = ImageEncoding::kRaw;
    /// An image id, or kNone: a DeviceGray image of one component (any size, no alpha, no soft
    /// mask of its own, not a stencil) drawn over the same unit square; its decoded value
    /// multiplies this image's alpha (PDF /SMask, §11.6.5.3). Its Decode applies; a /Matte
    /// (pre-blended colors) is not represented and renderers ignore it.
    uint32_t softMask = kNone;
};

enum class ShadingKind : uint8_t {
    kFunction = 1,          ///< f(x, y) over a domain (PDF type 1)
    kAxial = 2,             ///< f(t) along a line (type 2)
    kRadial = 3,            ///< f(t) between two circles (type 3)
    kFreeFormTriangles = 4, ///< independent triangles, 3 vertices each (type 4, strips unfolded)
    kLatticeTriangles = 5,  ///< a grid of vertices, `verticesPerRow` wide (type 5)
    kCoonsPatch = 6,        ///< 12 points per patch (type 6)
    kTensorPatch = 7,       ///< 16 points per patch (type 7)
};

/// A shading (PDF §8.7.4.5) in its own shading space.
struct Shading {
    ShadingKind kind = ShadingKind::kAxial;
    uint32_t space = kDeviceRGB;
    /// Axial: x0 y0 x1 y1; radial: x0 y0 r0 x1 y1 r1.
    std::array<float, 6> coords = {};
    /// Axial/radial: t0 t1. Function-based: x0 x1 y0 y1 (first four).
    std::array<float, 4> domain = {0, 1, 0, 1};
    std::array<bool, 2> extend = {false, false};
    Affine functionMatrix = {}; ///< function-based: domain space → shading space
    /// Axial, radial, function-based: colors = f(t) or f(x, y). Meshes: if set, each vertex
    /// carries one parameter t and the color is f(t); otherwise full colors.
    uint32_t function = kNone;
    std::vector<Point> meshPoints;
    std::vector<float> meshColors; ///< per vertex (triangles) or per patch corner (patches)
    uint32_t verticesPerRow = 0;   ///< lattice only
    std::vector<float> background; ///< empty = none (PDF Background, used by `sh`: never)
    Rect bbox = {};                ///< shading space; empty = none
};

/// A tiling pattern (PDF §8.7.3): the sub-list `cell` drawn in cell space, repeated every
/// xStep / yStep, mapped to page space by `matrix`.
struct TilingPattern {
    uint32_t cell = kNone; ///< sub-list id
    Rect bbox = {};
    float xStep = 0, yStep = 0;
    Affine matrix = {};
    bool colored = true; ///< false: PaintType 2, the cell paints with the paint's color
};

/// A run of commands in DisplayListData::commands.
struct SubList {
    uint32_t firstCommand = 0, commandCount = 0;
};

// ---------------------------------------------------------------------------------------------
// Commands

enum class CommandTag : uint8_t {
    kFillPath = 0,       ///< path, transform, fillRule, paint
    kStrokePath = 1,     ///< path, transform, stroke, paint
    kPushClipPath = 2,   ///< path, transform, fillRule; intersects the current clip
    kPushClipStroke = 3, ///< path, transform, stroke: clip to the stroke's outline
    kPopClip = 4,        ///< ends the innermost push
    kBeginGroup = 5,     ///< resource = group id (its bounds are in page space)
    kEndGroup = 6,
    /// resource = image id, transform: unit square → page space; paint optional (kNone =
    /// opaque Normal), only its alpha and blend apply.
    kDrawImage = 7,
    kDrawImageMask = 8, ///< resource = stencil image id, transform as kDrawImage, paint required
    kFillShading = 9,   ///< paint (kind kShading) fills the current clip region (PDF `sh`)
};
inline constexpr int kCommandTagCount = 10;

/// One command in paint order. Fields a tag does not use are kNone (or 0 for transform).
struct Command {
    CommandTag tag = CommandTag::kFillPath;
    FillRule fillRule = FillRule::kNonZero;
    uint32_t path = kNone;
    uint32_t transform = 0; ///< index into DisplayListData::transforms; 0 is the identity
    uint32_t paint = kNone;
    uint32_t stroke = kNone;
    uint32_t resource = kNone;
};

/// Stable lower-case names used by the JSON form and in error messages ("fillPath", ...).
const char* commandTagName(CommandTag tag);
const char* blendModeName(BlendMode mode);
const char* colorSpaceKindName(ColorSpaceKind kind);
const char* shadingKindName(ShadingKind kind);
const char* imageEncodingName(ImageEncoding encoding); ///< "raw", "png", "jpeg", "tiff"

} // namespace tessera::dl
