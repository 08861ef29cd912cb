#include "names_internal.h"

namespace tessera::dl {

const char* commandTagName(CommandTag tag) {
    switch (tag) {
    case CommandTag::kFillPath: return "fillPath";
    case CommandTag::kStrokePath: return "strokePath";
    case CommandTag::kPushClipPath: return "pushClipPath";
    case CommandTag::kPushClipStroke: return "pushClipStroke";
    case CommandTag::kPopClip: return "popClip";
    case CommandTag::kBeginGroup: return "beginGroup";
    case CommandTag::kEndGroup: return "endGroup";
    case CommandTag::kDrawImage: return "drawImage";
    case CommandTag::kDrawImageMask: return "drawImageMask";
    case CommandTag::kFillShading: return "fillShading";
    }
    return "unknown";
}

const char* blendModeName(BlendMode mode) {
    static constexpr const char* kNames[kBlendModeCount] = {
        "normal",     "multiply",   "screen",    "overlay",    "darken",     "lighten",
        "colorDodge", "colorBurn",  "hardLight", "softLight",  "difference", "exclusion",
        "hue",        "saturation", "color",     "luminosity",
    };
    const auto i = static_cast<unsigned>(mode);
    return i < kBlendModeCount ? kNames[i] : "unknown";
}

const char* colorSpaceKindName(ColorSpaceKind kind) {
    switch (kind) {
    case ColorSpaceKind::kGray: return "gray";
    case ColorSpaceKind::kRGB: return "rgb";
    case ColorSpaceKind::kCMYK: return "cmyk";
    case ColorSpaceKind::kSeparation: return "separation";
    case ColorSpaceKind::kDeviceN: return "deviceN";
    case ColorSpaceKind::kICC: return "icc";
    }
    return "unknown";
}

const char* shadingKindName(ShadingKind kind) {
    switch (kind) {
    case ShadingKind::kFunction: return "function";
    case ShadingKind::kAxial: return "axial";
    case ShadingKind::kRadial: return "radial";
    case ShadingKind::kFreeFormTriangles: return "freeFormTriangles";
    case ShadingKind::kLatticeTriangles: return "latticeTriangles";
    case ShadingKind::kCoonsPatch: return "coonsPatch";
    case ShadingKind::kTensorPatch: return "tensorPatch";
    }
    return "unknown";
}

const char* imageEncodingName(ImageEncoding encoding) {
    switch (encoding) {
    case ImageEncoding::kRaw: return "raw";
    case ImageEncoding::kPng: return "png";
    case ImageEncoding::kJpeg: return "jpeg";
    case ImageEncoding::kTiff: return "tiff";
    }
    return "unknown";
}

namespace detail {

const char* fillRuleName(FillRule rule) {
    switch (rule) {
    case FillRule::kNonZero: return "nonzero";
    case FillRule::kEvenOdd: return "evenodd";
    }
    return "unknown";
}

const char* lineJoinName(LineJoin join) {
    switch (join) {
    case LineJoin::kMiter: return "miter";
    case LineJoin::kRound: return "round";
    case LineJoin::kBevel: return "bevel";
    }
    return "unknown";
}

const char* lineCapName(LineCap cap) {
    switch (cap) {
    case LineCap::kButt: return "butt";
    case LineCap::kRound: return "round";
    case LineCap::kSquare: return "square";
    }
    return "unknown";
}

const char* paintKindName(PaintKind kind) {
    switch (kind) {
    case PaintKind::kSolid: return "solid";
    case PaintKind::kShading: return "shading";
    case PaintKind::kPattern: return "pattern";
    }
    return "unknown";
}

const char* softMaskKindName(SoftMaskKind kind) {
    switch (kind) {
    case SoftMaskKind::kAlpha: return "alpha";
    case SoftMaskKind::kLuminosity: return "luminosity";
    case SoftMaskKind::kLuminance: return "luminance";
    }
    return "unknown";
}

char verbLetter(Verb verb) {
    switch (verb) {
    case Verb::kMoveTo: return 'M';
    case Verb::kLineTo: return 'L';
    case Verb::kQuadTo: return 'Q';
    case Verb::kCubicTo: return 'C';
    case Verb::kClose: return 'Z';
    }
    return '?';
}

} // namespace detail
} // namespace tessera::dl
