#pragma once
/// \file
/// The display list: one immutable, validated description of a page, read by every backend.
///
/// `DisplayListData` is the mutable draft (flat arrays, filled by a builder, the JSON reader or
/// the wire decoder). `validate()` checks it once against `Limits` and wraps it in a
/// `DisplayList`, which is immutable and cannot be invalid: every index is in range, every
/// begin/push has its end/pop, nesting is under the limit, every number is finite.
/// A DisplayList is cheap to copy (shared ownership) and safe to read from many threads.

#include "tessera/dl/limits.h"
#include "tessera/dl/status.h"
#include "tessera/dl/types.h"

#include <memory>
#include <span>

namespace tessera::dl {

/// The draft form. All arrays are flat; records refer to each other by index.
struct DisplayListData {
    /// The page in page space (units of 1/72 inch for PDF; user units for SVG). Rendering maps
    /// this rectangle onto the output.
    Rect page = {0, 0, 612, 792};
    /// The document's output intent (PDF 32000-1:2008 §14.11.5): the index of the ICC profile
    /// of its intended output condition, or kNone. Its components name what it characterizes:
    /// a CMYK intent is the press, so NChannel output converts into it and DeviceCMYK is read in
    /// it; an RGB intent (PDF/A's usual sRGB) is the space DeviceRGB is read in; a gray one,
    /// DeviceGray's. A job's explicit output profile wins over it.
    uint32_t outputIntent = kNone;
    /// The page is painted on opaque white paper: the page group is non-isolated over it
    /// (PDF 32000-1:2008 §11.4.7), so page-level blend modes blend with the paper (Difference
    /// over paper inverts) — for a producer that imposes pages itself. False (the importer's
    /// choice, as PDFium and MuPDF render, and SVG's): the page is an isolated group on a
    /// transparent backdrop, then composited onto the medium. Either way a render holds only
    /// what the page paints, with its alpha: composited over white it is what the paper shows.
    bool paperBackdrop = false;

    std::vector<Command> commands;
    SubList main;                  ///< the page's own commands
    std::vector<SubList> subLists; ///< pattern cells and soft-mask contents

    std::vector<Verb> verbs;
    std::vector<Point> points;
    std::vector<PathRange> paths;
    std::vector<Affine> transforms = {Affine::identity()};
    std::vector<float> floats; ///< color components and dash arrays
    std::vector<Paint> paints;
    std::vector<StrokeStyle> strokes;
    std::vector<Group> groups;

    std::vector<ColorSpace> colorSpaces = {
        {ColorSpaceKind::kGray, 1, {}, kNone, kNone, kNone},
        {ColorSpaceKind::kRGB, 3, {}, kNone, kNone, kNone},
        {ColorSpaceKind::kCMYK, 4, {}, kNone, kNone, kNone},
    };
    std::vector<SampledFunction> functions;
    std::vector<IccProfile> iccProfiles;
    std::vector<SoftMask> softMasks;
    std::vector<Image> images;
    std::vector<Shading> shadings;
    std::vector<TilingPattern> patterns;
};

/// Where validation failed: the offending command's index in `commands` (kNone when the error
/// is not about one command) plus the status.
struct ValidationError {
    Status status;
    uint32_t commandIndex = kNone;
};

class DisplayList;

/// Checks `data` against `limits` and, if valid, freezes it. The error message names the
/// limit or rule and, where there is one, the offending command index ("command 12: ...").
[[nodiscard]] Result<DisplayList> validate(DisplayListData data, const Limits& limits = {});

/// An immutable, validated display list. Construct only through validate().
class DisplayList {
  public:
    DisplayList() = delete;

    const DisplayListData& data() const { return *mData; }
    const Rect& page() const { return mData->page; }
    /// DisplayListData::outputIntent.
    uint32_t outputIntent() const { return mData->outputIntent; }
    std::span<const Command> commands() const { return mData->commands; }
    std::span<const Command> commands(const SubList& list) const {
        return std::span<const Command>(mData->commands)
            .subspan(list.firstCommand, list.commandCount);
    }
    std::span<const Command> mainCommands() const { return commands(mData->main); }

    std::span<const Verb> verbs(const PathRange& p) const {
        return std::span<const Verb>(mData->verbs).subspan(p.firstVerb, p.verbCount);
    }
    std::span<const Point> points(const PathRange& p) const {
        return std::span<const Point>(mData->points).subspan(p.firstPoint, p.pointCount);
    }
    const PathRange& path(uint32_t id) const { return mData->paths[id]; }
    const Affine& transform(uint32_t id) const { return mData->transforms[id]; }
    const Paint& paint(uint32_t id) const { return mData->paints[id]; }
    const StrokeStyle& stroke(uint32_t id) const { return mData->strokes[id]; }
    std::span<const float> dashes(const StrokeStyle& s) const {
        return std::span<const float>(mData->floats).subspan(s.firstDash, s.dashCount);
    }
    /// Components of a solid paint (or of an uncolored pattern's color).
    std::span<const float> components(const Paint& p) const {
        return std::span<const float>(mData->floats)
            .subspan(p.firstComponent, mData->colorSpaces[p.space].components);
    }
    const ColorSpace& colorSpace(uint32_t id) const { return mData->colorSpaces[id]; }

    /// Deepest nesting of clips + groups reached in the main list (computed by validate()).
    uint32_t maxNesting() const { return mMaxNesting; }
    /// The limits validate() checked the list against. Decoders of encoded images check the
    /// decoded sizes against the same ones.
    const Limits& limits() const { return mLimits; }
    /// The memory the list's data holds, bytes (its arrays and resources; computed by
    /// validate()): what caches of lists budget with.
    uint64_t memoryBytes() const { return mMemoryBytes; }

  private:
    friend Result<DisplayList> validate(DisplayListData, const Limits&);
    DisplayList(std::shared_ptr<const DisplayListData> data, uint32_t maxNesting,
                const Limits& limits, uint64_t memoryBytes)
        : mData(std::move(data)), mMaxNesting(maxNesting), mLimits(limits),
          mMemoryBytes(memoryBytes) {}

    std::shared_ptr<const DisplayListData> mData;
    uint32_t mMaxNesting = 0;
    Limits mLimits;
    uint64_t mMemoryBytes = 0;
};

} // namespace tessera::dl
