// Colorant routing for Separation/DeviceN (PDF 32000-1 §8.6.6.4–5) and collectSpots().
#include "colorant_routing.h"

#include "tessera/render/color_manager.h"

#include <algorithm>
#include <array>

namespace tessera::render {
namespace detail {

int processInkIndex(std::string_view name) {
    static constexpr std::array<std::string_view, 4> kProcess = {"Cyan", "Magenta", "Yellow",
                                                                 "Black"};
    const auto it = std::find(kProcess.begin(), kProcess.end(), name);
    return it == kProcess.end() ? -1 : int(it - kProcess.begin());
}

bool isSpotName(std::string_view name) {
    return processInkIndex(name) < 0 && name != "All" && name != "None";
}

ColorantRoute routeColorants(const dl::ColorSpace& space, const std::vector<std::string>& spots) {
    ColorantRoute route;
    // §8.6.6.4: "All" is special only in a Separation; in a DeviceN it is an ordinary name,
    // which no output lists, so that space goes through its alternate.
    if (space.kind == dl::ColorSpaceKind::kSeparation && space.colorants[0] == "All") {
        route.kind = ColorantRoute::Kind::kAll;
        return route;
    }
    route.channels.reserve(space.colorants.size());
    for (const std::string& name : space.colorants) {
        if (name == "None") {
            route.channels.push_back(-1); // never marks (§8.6.6.4)
            continue;
        }
        if (const int process = processInkIndex(name); process >= 0) {
            route.channels.push_back(process);
            continue;
        }
        const auto it = std::find(spots.begin(), spots.end(), name);
        if (it == spots.end()) {
            route.channels.clear();
            return route; // kAlternate
        }
        route.channels.push_back(int32_t(4 + (it - spots.begin())));
    }
    route.kind = ColorantRoute::Kind::kChannels;
    return route;
}

SpotSource findSpotSource(const dl::DisplayList& list, const std::string& spot) {
    const auto& spaces = list.data().colorSpaces;
    SpotSource deviceN;
    for (uint32_t i = 0; i < spaces.size(); ++i) {
        const dl::ColorSpace& cs = spaces[i];
        if (cs.kind == dl::ColorSpaceKind::kSeparation && cs.colorants[0] == spot) return {i, 0};
        if (cs.kind != dl::ColorSpaceKind::kDeviceN || deviceN.space != dl::kNone) continue;
        const auto it = std::find(cs.colorants.begin(), cs.colorants.end(), spot);
        if (it != cs.colorants.end()) deviceN = {i, uint32_t(it - cs.colorants.begin())};
    }
    return deviceN;
}

Status validateSpots(const std::vector<std::string>& spots) {
    if (spots.size() > kMaxOutputInks - 4)
        return Status(ErrorCode::kInvalidArgument,
                      "OutputSpace::spots: " + std::to_string(spots.size()) + " spots, at most " +
                          std::to_string(kMaxOutputInks - 4));
    for (size_t i = 0; i < spots.size(); ++i) {
        const std::string& name = spots[i];
        if (name.empty() || !isSpotName(name))
            return Status(ErrorCode::kInvalidArgument,
                          "OutputSpace::spots: \"" + name +
                              "\" is not a spot name (empty, a process ink, All or None)");
        if (std::find(spots.begin(), spots.begin() + long(i), name) != spots.begin() + long(i))
            return Status(ErrorCode::kInvalidArgument,
                          "OutputSpace::spots: \"" + name + "\" is listed twice");
    }
    return Status::ok();
}

} // namespace detail

namespace {

/// Walks the list in paint order, descending into pattern cells and soft-mask contents where
/// they are used, and records each spot name at its first use.
class SpotCollector {
  public:
    explicit SpotCollector(const dl::DisplayList& list)
        : mList(list), mData(list.data()), mSpaceSeen(mData.colorSpaces.size(), false),
          mSubListSeen(mData.subLists.size(), false) {}

    std::vector<std::string> run() {
        walk(mData.main);
        return std::move(mSpots);
    }

  private:
    void walk(const dl::SubList& subList) {
        for (const dl::Command& c : mList.commands(subList))
            command(c);
    }
    void subList(uint32_t id) {
        if (id >= mSubListSeen.size() || mSubListSeen[id]) return;
        mSubListSeen[id] = true;
        walk(mData.subLists[id]);
    }
    void command(const dl::Command& c) {
        switch (c.tag) {
        case dl::CommandTag::kFillPath:
        case dl::CommandTag::kStrokePath:
        case dl::CommandTag::kDrawImageMask:
        case dl::CommandTag::kFillShading: paint(c.paint); return;
        case dl::CommandTag::kDrawImage: {
            // The image's paint contributes only alpha and blend, no color.
            const dl::Image& image = mData.images[c.resource];
            if (!image.isMask) space(image.space);
            return;
        }
        case dl::CommandTag::kBeginGroup: {
            const dl::Group& group = mData.groups[c.resource];
            space(group.colorSpace);
            if (group.softMask != dl::kNone) {
                const dl::SoftMask& mask = mData.softMasks[group.softMask];
                space(mask.backdropSpace);
                subList(mask.content);
            }
            return;
        }
        default: return;
        }
    }
    void paint(uint32_t id) {
        if (id >= mData.paints.size()) return;
        const dl::Paint& p = mData.paints[id];
        switch (p.kind) {
        case dl::PaintKind::kSolid: space(p.space); return;
        case dl::PaintKind::kShading: space(mData.shadings[p.shading].space); return;
        case dl::PaintKind::kPattern: {
            const dl::TilingPattern& pattern = mData.patterns[p.pattern];
            if (!pattern.colored) space(p.space); // PaintType 2 paints with the paint's color
            subList(pattern.cell);
            return;
        }
        }
    }
    void space(uint32_t id) {
        if (id >= mSpaceSeen.size() || mSpaceSeen[id]) return;
        mSpaceSeen[id] = true;
        const dl::ColorSpace& cs = mData.colorSpaces[id];
        if (cs.kind != dl::ColorSpaceKind::kSeparation && cs.kind != dl::ColorSpaceKind::kDeviceN)
            return;
        for (const std::string& name : cs.colorants)
            if (detail::isSpotName(name) &&
                std::find(mSpots.begin(), mSpots.end(), name) == mSpots.end())
                mSpots.push_back(name);
    }

    const dl::DisplayList& mList;
    const dl::DisplayListData& mData;
    std::vector<bool> mSpaceSeen, mSubListSeen;
    std::vector<std::string> mSpots;
};

} // namespace

std::vector<std::string> collectSpots(const dl::DisplayList& list) {
    return SpotCollector(list).run();
}

} // namespace tessera::render
