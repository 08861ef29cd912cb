#pragma once
/// \file
/// The SVG document tree the SVG front end works on: elements of the SVG namespace with their
/// attributes, parsed from XML by libxml2 (svg_parse.h), styled by the CSS cascade (svg_css.h),
/// converted to a display list (svg_convert.h). Plain values; one tree per import.

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace tessera::import::svg {

inline constexpr uint32_t kNoElement = 0xFFFFFFFFu;

/// `text` without leading and trailing XML / CSS white space (space, tab, LF, CR, FF).
inline std::string_view trim(std::string_view text) {
    const auto space = [](char c) {
        return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f';
    };
    while (!text.empty() && space(text.front()))
        text.remove_prefix(1);
    while (!text.empty() && space(text.back()))
        text.remove_suffix(1);
    return text;
}

/// One element. Elements outside the SVG namespace are kept (so selectors and `switch` see
/// them) with `foreign` set; their subtrees are never rendered.
struct Element {
    std::string name; ///< local name: "rect", "g", ...
    bool foreign = false;
    /// Attributes as written, local names (xlink:href is "href" unless an href is also there).
    std::map<std::string, std::string, std::less<>> attributes;
    /// Properties after the cascade (svg_css.h applyCascade): presentation attributes, then
    /// style sheet declarations by specificity and order, then the `style` attribute, then
    /// `!important` ones; specified values as text, not inherited. Before the cascade: empty.
    std::map<std::string, std::string, std::less<>> properties;
    uint32_t parent = kNoElement;
    std::vector<uint32_t> children; ///< element indices, document order
    std::string text;               ///< character data directly inside (for <style>)
    /// The same character data in its place among the children (for text content): each run
    /// with the number of child elements before it.
    struct TextRun {
        uint32_t childrenBefore;
        std::string text;
    };
    std::vector<TextRun> textRuns;

    const std::string* attribute(std::string_view key) const {
        const auto it = attributes.find(key);
        return it == attributes.end() ? nullptr : &it->second;
    }
    const std::string* property(std::string_view key) const {
        const auto it = properties.find(key);
        return it == properties.end() ? nullptr : &it->second;
    }
    /// The property's value without surrounding white space, or `fallback` when it is unset.
    std::string_view propertyOr(std::string_view key, std::string_view fallback) const {
        const std::string* value = property(key);
        return value ? trim(*value) : fallback;
    }
};

/// Whether `name` is one of SVG's basic shapes or path (SVG 2 §10: the shape elements).
inline bool isShapeElement(std::string_view name) {
    return name == "rect" || name == "circle" || name == "ellipse" || name == "line" ||
           name == "polyline" || name == "polygon" || name == "path";
}

/// Whether `name` may hold the characters of SVG text (SVG 1.1 §10: text content elements,
/// and `a` inside them); only these keep Element::textRuns.
inline bool holdsTextContent(std::string_view name) {
    return name == "text" || name == "tspan" || name == "textPath" || name == "a";
}

/// The whole tree. elements[root] is the outermost <svg>.
struct Document {
    std::vector<Element> elements;
    uint32_t root = kNoElement;
    std::unordered_map<std::string, uint32_t> ids; ///< first element with each id
    std::string baseDirectory; ///< for relative file references; empty = none allowed

    const Element& at(uint32_t index) const { return elements[index]; }
    uint32_t find(std::string_view id) const {
        const auto it = ids.find(std::string(id));
        return it == ids.end() ? kNoElement : it->second;
    }
};

} // namespace tessera::import::svg
