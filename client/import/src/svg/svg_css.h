#pragma once
/// \file
/// The CSS cascade of the SVG front end: presentation attributes, <style> sheets and `style`
/// attributes resolved into each Element's `properties` (svg_dom.h). Static documents only:
/// no external sheets are loaded, no media queries are evaluated, dynamic pseudo-classes
/// (:hover, ...) never match. Pure functions of their arguments; no state between calls.

#include "svg_dom.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace tessera::import::svg {

/// The most compound selectors one complex selector may chain (`a b c` has 3). Matching
/// recurses once per compound, so a longer selector is counted as unsupported and matches
/// nothing rather than risking the stack on hostile input.
inline constexpr size_t kMaxSelectorCompounds = 256;

/// Whether `name` (case-sensitive, as attribute names are in XML) is an SVG presentation
/// attribute: SVG 1.1 §6.4 plus the SVG 2 / CSS properties resvg honours as attributes
/// (mix-blend-mode, isolation, paint-order, mask-type, vector-effect, transform-origin, the
/// font-* and text-* longhands, white-space, line-height for `lh` units). Shorthands
/// (`marker`, `font`) are not, and neither is `transform`: that attribute stays in
/// Element::attributes.
bool isPresentationAttribute(std::string_view name);

/// One `name: value` declaration of a CSS declaration block.
struct Declaration {
    std::string name;       ///< ASCII lower-cased property name
    std::string value;      ///< trimmed, without comments and without `!important`
    bool important = false; ///< the value ended in `!important`
};

/// Parses a CSS declaration block ("fill: red; stroke : blue !important; /* c */"): names
/// lower-cased, values trimmed, comments removed, malformed declarations (no colon, a name
/// that is not an identifier, an empty value) skipped. `;` inside strings, (), [] and {} does
/// not end a declaration. Never fails; returns the declarations in written order.
std::vector<Declaration> parseDeclarations(std::string_view text);

/// What the cascade met and could not honour; counted once per selector / at-rule as
/// written, not per element.
struct CascadeStats {
    uint32_t unsupportedSelectors = 0; ///< selectors of a list that match nothing
    uint32_t unsupportedAtRules = 0;   ///< @import, @media, @font-face, ... (all skipped)
};

/// Fills every element's `properties` with its cascaded (specified, not inherited) values,
/// replacing what was there. Lowest to highest: presentation attributes, style sheet
/// declarations by selector specificity then rule order, the `style` attribute, `!important`
/// sheet declarations (same order), `!important` `style` attribute declarations.
///
/// Style sheets are the text of every non-foreign <style> element whose `type` is absent,
/// empty or (ASCII case-insensitively) "text/css", taken in document order wherever they sit
/// (a sheet after the element it styles applies too). Presentation attribute values are
/// trimmed; CSS `marker` sets marker-start, marker-mid and marker-end. Names from CSS that are
/// not presentation attributes (`height`, `transform`, ...) are stored too; the converter
/// decides.
///
/// Selectors: type (case-sensitive local name), `*`, `.class`, `#id`, `[a]`, `[a=v]`, `~=`,
/// `|=`, `^=`, `$=`, `*=` (values case-sensitive), compounds of those, the combinators ` `, `>`,
/// `+`, `~` (element siblings), `:first-child`, `:last-child` (the root is both). Any other
/// selector (`:hover`, `::before`, `:not()`, `ns|a`, attribute flags, CSS escapes, a syntax
/// error, more than kMaxSelectorCompounds compounds) is counted and matches nothing; the other
/// selectors of its list still apply. Never fails.
CascadeStats applyCascade(Document& document);

} // namespace tessera::import::svg
