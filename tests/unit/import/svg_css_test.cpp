// The SVG front end's CSS cascade (svg/svg_css.h): declaration parsing, selector matching and the
// order presentation attributes, sheets, `style` attributes and `!important` resolve in. Cases
// named after a resvg test (tests/structure/style/*.svg) reproduce that test's document.
#include "svg/svg_css.h"
#include "svg/svg_font.h"

#include <gtest/gtest.h>
#include <initializer_list>
#include <string>
#include <utility>

namespace tessera::import::svg {
namespace {

using Attributes = std::initializer_list<std::pair<const char*, const char*>>;

/// Builds a Document by hand: an <svg> root, then elements appended under a given parent.
class TestDocument {
  public:
    TestDocument() { mDocument.root = add(kNoElement, "svg"); }

    uint32_t root() const { return mDocument.root; }

    uint32_t add(uint32_t parent, const char* name, Attributes attributes = {}) {
        const auto index = static_cast<uint32_t>(mDocument.elements.size());
        Element element;
        element.name = name;
        element.parent = parent;
        for (const auto& [key, value] : attributes)
            element.attributes[key] = value;
        mDocument.elements.push_back(std::move(element));
        if (parent != kNoElement) mDocument.elements[parent].children.push_back(index);
        if (const std::string* id = mDocument.elements[index].attribute("id"))
            mDocument.ids.emplace(*id, index);
        return index;
    }

    /// A <style> element under the root holding `sheet`.
    uint32_t addStyle(const std::string& sheet, Attributes attributes = {}) {
        const uint32_t index = add(root(), "style", attributes);
        mDocument.elements[index].text = sheet;
        return index;
    }

    Element& at(uint32_t index) { return mDocument.elements[index]; }

    CascadeStats cascade() { return applyCascade(mDocument); }

    /// The cascaded value of `name` on `element`, "<unset>" when the cascade set none.
    std::string property(uint32_t element, std::string_view name) const {
        const std::string* value = mDocument.at(element).property(name);
        return value ? *value : "<unset>";
    }

  private:
    Document mDocument;
};

/// The fill a lone <rect id="r" class="a b" x="1"> under the root gets from `sheet`.
std::string fillFromSheet(const std::string& sheet,
                          Attributes rectAttributes = {{"id", "r"}, {"class", "a b"}, {"x", "1"}}) {
    TestDocument doc;
    doc.addStyle(sheet);
    const uint32_t rect = doc.add(doc.root(), "rect", rectAttributes);
    doc.cascade();
    return doc.property(rect, "fill");
}

// --- declarations -----------------------------------------------------------------------------

TEST(SvgCssDeclarations, NamesAreLowerCasedValuesTrimmedImportantTaken) {
    const auto declarations =
        parseDeclarations(" FILL : Red ;stroke:blue !important; opacity: 0.5 ! IMPORTANT ");
    ASSERT_EQ(declarations.size(), 3u);
    EXPECT_EQ(declarations[0].name, "fill");
    EXPECT_EQ(declarations[0].value, "Red");
    EXPECT_FALSE(declarations[0].important);
    EXPECT_EQ(declarations[1].name, "stroke");
    EXPECT_EQ(declarations[1].value, "blue");
    EXPECT_TRUE(declarations[1].important);
    EXPECT_EQ(declarations[2].value, "0.5");
    EXPECT_TRUE(declarations[2].important);
}

TEST(SvgCssDeclarations, MalformedDeclarationsAreSkipped) {
    const auto declarations = parseDeclarations(
        "fill red; : blue; stroke: ; 1x: 2; fi ll: 3; opacity: !important;; stroke-width: 2");
    ASSERT_EQ(declarations.size(), 1u);
    EXPECT_EQ(declarations[0].name, "stroke-width");
    EXPECT_EQ(declarations[0].value, "2");
}

TEST(SvgCssDeclarations, CommentsAreRemoved) {
    // resvg structure/style-attribute/comments.svg
    const auto declarations =
        parseDeclarations("/*text*/fill:green/*text*/;/* a; b */stroke:/**/x");
    ASSERT_EQ(declarations.size(), 2u);
    EXPECT_EQ(declarations[0].name, "fill");
    EXPECT_EQ(declarations[0].value, "green");
    EXPECT_EQ(declarations[1].name, "stroke");
    EXPECT_EQ(declarations[1].value, "x");
    // A comment separates tokens (CSS Syntax 3 §4.3.2), like whitespace.
    EXPECT_EQ(parseDeclarations("stroke-dasharray: 1/**/2").at(0).value, "1 2");
}

TEST(SvgCssDeclarations, SemicolonsInStringsAndFunctionsDoNotSplit) {
    const auto declarations =
        parseDeclarations("font-family: 'a;b', \"/*c*/\"; fill: url(data:x;base64,AA); x: [;]");
    ASSERT_EQ(declarations.size(), 3u);
    EXPECT_EQ(declarations[0].value, "'a;b', \"/*c*/\"");
    EXPECT_EQ(declarations[1].value, "url(data:x;base64,AA)");
    EXPECT_EQ(declarations[2].value, "[;]");
}

// --- presentation attributes ------------------------------------------------------------------

TEST(SvgCssPresentation, KnowsTheListAndNotShorthandsOrTransform) {
    for (const char* name :
         {"fill", "stroke-dasharray", "opacity", "font-family", "text-anchor", "marker-end",
          "transform-origin", "stop-color", "paint-order", "writing-mode", "line-height"})
        EXPECT_TRUE(isPresentationAttribute(name)) << name;
    for (const char* name :
         {"transform", "marker", "font", "height", "x", "d", "style", "class", "Fill", "", "fill ",
          // only from CSS (resvg's painting/mix-blend-mode/as-property, isolation/as-property)
          "mix-blend-mode", "isolation"})
        EXPECT_FALSE(isPresentationAttribute(name)) << name;
}

TEST(SvgCssPresentation, PresentationAttributesAreCopiedOthersAreNot) {
    TestDocument doc;
    const uint32_t rect = doc.add(
        doc.root(), "rect",
        {{"fill", " green "}, {"height", "5"}, {"transform", "scale(2)"}, {"marker", "url(#m)"}});
    doc.cascade();
    EXPECT_EQ(doc.property(rect, "fill"), "green");
    EXPECT_EQ(doc.property(rect, "height"), "<unset>");
    EXPECT_EQ(doc.property(rect, "transform"), "<unset>");
    EXPECT_EQ(doc.property(rect, "marker-start"), "<unset>");
    EXPECT_EQ(doc.property(rect, "marker"), "<unset>");
}

TEST(SvgCssPresentation, CascadeReplacesEarlierProperties) {
    TestDocument doc;
    const uint32_t rect = doc.add(doc.root(), "rect", {{"fill", "green"}});
    doc.at(rect).properties["stroke"] = "stale";
    doc.cascade();
    EXPECT_EQ(doc.property(rect, "stroke"), "<unset>");
    EXPECT_EQ(doc.property(rect, "fill"), "green");
}

// --- cascade order ----------------------------------------------------------------------------

TEST(SvgCssCascade, PresentationAttributeLosesToUniversalRule) {
    // resvg structure/style/universal-selector.svg, with a presentation attribute to beat.
    EXPECT_EQ(fillFromSheet("* { fill: green }", {{"fill", "red"}}), "green");
    EXPECT_EQ(fillFromSheet("circle { fill: green }", {{"fill", "red"}}), "red");
}

TEST(SvgCssCascade, HigherSpecificityWinsWhateverTheOrder) {
    EXPECT_EQ(fillFromSheet("#r { fill: green } rect.a.b[x] { fill: red } rect { fill: red }"),
              "green");
    EXPECT_EQ(fillFromSheet(".a { fill: green } rect { fill: red }"), "green");
    EXPECT_EQ(fillFromSheet("rect[x] { fill: green } .a { fill: red }"), "green");
    EXPECT_EQ(fillFromSheet("svg rect { fill: green } rect { fill: red } * { fill: red }"),
              "green");
}

TEST(SvgCssCascade, RuleSpecificityCountsTypesNotUniversals) {
    // resvg structure/style/rule-specificity.svg: (1,0,3) beats (1,0,2) though written first.
    TestDocument doc;
    doc.addStyle("g#g1 * g * * rect { fill:green }\n g#g1 * * rect { fill:red }");
    uint32_t parent = doc.root();
    for (const char* id : {"g1", "g2", "g3", "g4", "g5"})
        parent = doc.add(parent, "g", {{"id", id}});
    const uint32_t rect = doc.add(parent, "rect", {{"id", "rect1"}});
    doc.cascade();
    EXPECT_EQ(doc.property(rect, "fill"), "green");
}

TEST(SvgCssCascade, DocumentOrderBreaksTies) {
    EXPECT_EQ(fillFromSheet(".a { fill: red } .b { fill: green }"), "green");
    EXPECT_EQ(fillFromSheet(".b { fill: green } .a { fill: red }"), "red");
    // Across sheets too, and within one block the later declaration wins.
    TestDocument doc;
    doc.addStyle("rect { fill: red; fill: blue }");
    const uint32_t rect = doc.add(doc.root(), "rect");
    doc.addStyle("rect { fill: green }"); // resvg structure/style/style-after-usage.svg
    doc.cascade();
    EXPECT_EQ(doc.property(rect, "fill"), "green");
}

TEST(SvgCssCascade, SelectorListTakesItsMostSpecificMatchingSelector) {
    // `rect, #r` matches #r with (1,0,0), which beats the later (0,2,1).
    EXPECT_EQ(fillFromSheet("rect, #r { fill: green } rect.a.b { fill: red }"), "green");
    EXPECT_EQ(fillFromSheet("rect, #other { fill: red } rect.a.b { fill: green }"), "green");
}

TEST(SvgCssCascade, StyleAttributeBeatsSheets) {
    // resvg structure/style/resolve-order.svg
    EXPECT_EQ(fillFromSheet(".fil {fill:blue}", {{"style", "fill:green"}, {"class", "fil"}}),
              "green");
    EXPECT_EQ(fillFromSheet("#r { fill: blue }", {{"id", "r"}, {"style", "fill:green"}}), "green");
}

TEST(SvgCssCascade, ImportantSheetDeclarationBeatsStyleAttributeAndLaterRules) {
    // resvg structure/style/important.svg
    EXPECT_EQ(fillFromSheet("#r { fill: green !important; } #r { fill: red; }"), "green");
    EXPECT_EQ(fillFromSheet("rect { fill: green !important }", {{"style", "fill: red"}}), "green");
    // Among !important sheet declarations specificity still decides.
    EXPECT_EQ(fillFromSheet("#r { fill: green !important } rect { fill: red !important }"),
              "green");
}

TEST(SvgCssCascade, ImportantStyleAttributeBeatsImportantSheet) {
    EXPECT_EQ(fillFromSheet("#r { fill: red !important }",
                            {{"id", "r"}, {"style", "fill: green !important; fill: blue"}}),
              "green");
}

TEST(SvgCssCascade, OnlyCssStyleElementsAreSheets) {
    // resvg structure/style/invalid-type.svg
    TestDocument doc;
    doc.addStyle(".fil { fill: red; }", {{"type", "no-a-css"}});
    const uint32_t foreign = doc.addStyle("rect { stroke: red }");
    doc.at(foreign).foreign = true;
    const uint32_t rect = doc.add(doc.root(), "rect", {{"class", "fil"}, {"fill", "green"}});
    doc.cascade();
    EXPECT_EQ(doc.property(rect, "fill"), "green");
    EXPECT_EQ(doc.property(rect, "stroke"), "<unset>");

    TestDocument typed;
    typed.addStyle("rect { fill: green }", {{"type", "text/css"}});
    typed.addStyle("rect { stroke: green }", {{"type", ""}});
    typed.addStyle("rect { opacity: 0.5 }", {{"type", "Text/CSS"}});
    typed.addStyle("rect { stroke-width: 2 }", {{"type", "text/css; charset=utf-8"}});
    const uint32_t typedRect = typed.add(typed.root(), "rect");
    typed.cascade();
    EXPECT_EQ(typed.property(typedRect, "fill"), "green");
    EXPECT_EQ(typed.property(typedRect, "stroke"), "green");
    EXPECT_EQ(typed.property(typedRect, "opacity"), "0.5");
    EXPECT_EQ(typed.property(typedRect, "stroke-width"), "<unset>");
}

TEST(SvgCssCascade, NonPresentationalNamesFromCssAreStored) {
    // resvg structure/style/non-presentational-attribute.svg: stored; the converter decides
    // (resvg's PNG shows no rect: `height` from CSS is not honoured in SVG 1.1).
    TestDocument doc;
    doc.addStyle("#rect1 { height:160px }");
    const uint32_t rect = doc.add(doc.root(), "rect", {{"id", "rect1"}, {"width", "160"}});
    doc.cascade();
    EXPECT_EQ(doc.property(rect, "height"), "160px");
    EXPECT_EQ(doc.property(rect, "width"), "<unset>");
}

TEST(SvgCssCascade, CssTransformIsStored) {
    // resvg structure/style/transform.svg and structure/style-attribute/transform.svg
    TestDocument doc;
    doc.addStyle("#rect1 { transform:scale(2) }");
    const uint32_t fromSheet = doc.add(doc.root(), "rect", {{"id", "rect1"}});
    const uint32_t fromStyle =
        doc.add(doc.root(), "rect", {{"style", "transform:scale(3)"}, {"transform", "x"}});
    doc.cascade();
    EXPECT_EQ(doc.property(fromSheet, "transform"), "scale(2)");
    EXPECT_EQ(doc.property(fromStyle, "transform"), "scale(3)");
}

TEST(SvgCssCascade, MarkerShorthandSetsAllThreeMarkers) {
    // resvg painting/marker/the-marker-property-in-CSS.svg
    TestDocument doc;
    doc.addStyle("#path1 { marker:url(#marker1) } path { marker-end: none }");
    const uint32_t path = doc.add(doc.root(), "path", {{"id", "path1"}});
    const uint32_t styled =
        doc.add(doc.root(), "path", {{"style", "marker: url(#b); marker-mid: none"}});
    doc.cascade();
    for (const char* name : {"marker-start", "marker-mid", "marker-end"})
        EXPECT_EQ(doc.property(path, name), "url(#marker1)") << name;
    EXPECT_EQ(doc.property(path, "marker"), "<unset>");
    EXPECT_EQ(doc.property(styled, "marker-start"), "url(#b)");
    EXPECT_EQ(doc.property(styled, "marker-mid"), "none");
    EXPECT_EQ(doc.property(styled, "marker-end"), "url(#b)"); // the style attribute beats `path`
}

// --- style sheet syntax -----------------------------------------------------------------------

TEST(SvgCssSheet, CommentsAreIgnored) {
    EXPECT_EQ(fillFromSheet("/* #r { fill: red } */ rect /* c */ { /* fill: red; */ fill: /**/ "
                            "green /* } */ }"),
              "green");
}

TEST(SvgCssSheet, StrayCdataAndHtmlCommentMarkersAreIgnored) {
    EXPECT_EQ(fillFromSheet("<![CDATA[ rect { fill: green } ]]>"), "green");
    EXPECT_EQ(fillFromSheet("<!-- rect { fill: green } -->"), "green");
}

TEST(SvgCssSheet, AtRulesAreSkippedAndCounted) {
    TestDocument doc;
    doc.addStyle("@import url(x.css);\n@media print { rect { fill: red } @page { } }\n"
                 "rect { fill: green }\n@font-face { font-family: x; src: url('a;}') }\n"
                 "rect { stroke: green }");
    const uint32_t rect = doc.add(doc.root(), "rect");
    const CascadeStats stats = doc.cascade();
    EXPECT_EQ(stats.unsupportedAtRules, 3u);
    EXPECT_EQ(stats.unsupportedSelectors, 0u);
    EXPECT_EQ(doc.property(rect, "fill"), "green");
    EXPECT_EQ(doc.property(rect, "stroke"), "green");
}

TEST(SvgCssSheet, ExternalImportIsNotLoaded) {
    // resvg structure/style/external-CSS.svg: an @import without `;` ends the sheet; the
    // expected PNG shows the rect still red (no external sheet is loaded).
    TestDocument doc;
    doc.addStyle("\n        @import \"../../../resources/green.css\"\n    ");
    const uint32_t rect = doc.add(doc.root(), "rect", {{"fill", "red"}});
    EXPECT_EQ(doc.cascade().unsupportedAtRules, 1u);
    EXPECT_EQ(doc.property(rect, "fill"), "red");
}

TEST(SvgCssSheet, UnclosedBlockStillApplies) {
    EXPECT_EQ(fillFromSheet("rect { fill: green"), "green");
    EXPECT_EQ(fillFromSheet("rect { fill: green } circle"), "green");
}

// --- selectors --------------------------------------------------------------------------------

TEST(SvgCssSelectors, TypeSelectorsAreCaseSensitive) {
    EXPECT_EQ(fillFromSheet("rect { fill: green }"), "green");
    EXPECT_EQ(fillFromSheet("RECT { fill: green }"), "<unset>");
    TestDocument doc;
    doc.addStyle("linearGradient { stop-color: green } lineargradient { stop-color: red }");
    const uint32_t gradient = doc.add(doc.root(), "linearGradient");
    doc.cascade();
    EXPECT_EQ(doc.property(gradient, "stop-color"), "green");
}

TEST(SvgCssSelectors, ClassIdAndUniversal) {
    // resvg structure/style/class-selector.svg, iD-selector.svg
    EXPECT_EQ(fillFromSheet(".b { fill: green }"), "green"); // class="a b"
    EXPECT_EQ(fillFromSheet(".ab { fill: green }"), "<unset>");
    EXPECT_EQ(fillFromSheet(".a.b { fill: green }"), "green");
    EXPECT_EQ(fillFromSheet(".a.c { fill: green }"), "<unset>");
    EXPECT_EQ(fillFromSheet("#r { fill: green }"), "green");
    EXPECT_EQ(fillFromSheet("#R { fill: green }"), "<unset>");
    EXPECT_EQ(fillFromSheet("*.a { fill: green }"), "green");
    EXPECT_EQ(fillFromSheet("rect.a#r[x] { fill: green }"), "green");
    EXPECT_EQ(fillFromSheet("circle.a#r[x] { fill: green }"), "<unset>");
}

TEST(SvgCssSelectors, AttributeSelectors) {
    // resvg structure/style/attribute-selector.svg is `[x]`.
    const Attributes rect = {{"x", "1"}, {"lang", "en-GB"}, {"data", "one two three"}};
    const std::pair<const char*, bool> cases[] = {
        {"[x]", true},          {"[y]", false},
        {"[x=1]", true},        {"[x=\"1\"]", true},
        {"[x='2']", false},     {"[data~=two]", true},
        {"[data~=tw]", false},  {"[lang|=en]", true},
        {"[lang|=e]", false},   {"[data^=one]", true},
        {"[data^=two]", false}, {"[data$=three]", true},
        {"[data$=two]", false}, {"[data*=\"o t\"]", true},
        {"[data*=xyz]", false}, {"[ x = 1 ]", true},
        {"[data^='']", false},  {"[X]", false},
    };
    for (const auto& [selector, matches] : cases)
        EXPECT_EQ(fillFromSheet(std::string(selector) + " { fill: green }", rect),
                  matches ? "green" : "<unset>")
            << selector;
}

TEST(SvgCssSelectors, Combinators) {
    // <svg><g class="outer"><g class="inner"><rect class="first"/><circle/><path/></g></g></svg>
    const auto fillOf = [](const std::string& sheet, const char* target) {
        TestDocument doc;
        doc.addStyle(sheet);
        const uint32_t outer = doc.add(doc.root(), "g", {{"class", "outer"}});
        const uint32_t inner = doc.add(outer, "g", {{"class", "inner"}});
        const uint32_t rect = doc.add(inner, "rect", {{"class", "first"}});
        const uint32_t circle = doc.add(inner, "circle");
        const uint32_t path = doc.add(inner, "path");
        doc.cascade();
        const std::string name = target;
        const uint32_t element = name == "rect" ? rect : name == "circle" ? circle : path;
        return doc.property(element, "fill");
    };
    // resvg structure/style/combined-selectors.svg is `svg > rect`.
    EXPECT_EQ(fillOf("svg > g > g > rect { fill: green }", "rect"), "green");
    EXPECT_EQ(fillOf("svg > rect { fill: green }", "rect"), "<unset>");
    EXPECT_EQ(fillOf(".outer rect { fill: green }", "rect"), "green");
    EXPECT_EQ(fillOf(".outer>rect { fill: green }", "rect"), "<unset>");
    EXPECT_EQ(fillOf("svg .inner > circle { fill: green }", "circle"), "green");
    EXPECT_EQ(fillOf(".first + circle { fill: green }", "circle"), "green");
    EXPECT_EQ(fillOf(".first + path { fill: green }", "path"), "<unset>");
    EXPECT_EQ(fillOf(".first ~ path { fill: green }", "path"), "green");
    EXPECT_EQ(fillOf("path ~ .first { fill: green }", "rect"), "<unset>");
    EXPECT_EQ(fillOf("style ~ g path { fill: green }", "path"), "green");
    EXPECT_EQ(fillOf("rect~circle+path { fill: green }", "path"), "green");
    EXPECT_EQ(fillOf(".inner + * { fill: green }", "circle"), "<unset>");
}

TEST(SvgCssSelectors, DescendantMatchingBacktracksPastAFailedChildStep) {
    // `.a > .b .c` on .a > .b > .x > .b > .c: the nearest .b's parent is not .a, the outer is.
    TestDocument doc;
    doc.addStyle(".a > .b .c { fill: green }");
    const uint32_t a = doc.add(doc.root(), "g", {{"class", "a"}});
    const uint32_t outerB = doc.add(a, "g", {{"class", "b"}});
    const uint32_t x = doc.add(outerB, "g", {{"class", "x"}});
    const uint32_t innerB = doc.add(x, "g", {{"class", "b"}});
    const uint32_t c = doc.add(innerB, "rect", {{"class", "c"}});
    const uint32_t notUnderA = doc.add(doc.root(), "rect", {{"class", "c"}});
    doc.cascade();
    EXPECT_EQ(doc.property(c, "fill"), "green");
    EXPECT_EQ(doc.property(notUnderA, "fill"), "<unset>");
}

TEST(SvgCssSelectors, FirstAndLastChildCountElementsOnly) {
    TestDocument doc;
    doc.addStyle("g > :first-child { fill: green } g > :LAST-CHILD { stroke: green }");
    const uint32_t g = doc.add(doc.root(), "g");
    const uint32_t first = doc.add(g, "rect");
    const uint32_t middle = doc.add(g, "rect");
    const uint32_t last = doc.add(g, "rect");
    doc.cascade();
    EXPECT_EQ(doc.property(first, "fill"), "green");
    EXPECT_EQ(doc.property(first, "stroke"), "<unset>");
    EXPECT_EQ(doc.property(middle, "fill"), "<unset>");
    EXPECT_EQ(doc.property(middle, "stroke"), "<unset>");
    EXPECT_EQ(doc.property(last, "fill"), "<unset>");
    EXPECT_EQ(doc.property(last, "stroke"), "green");
    // The <style> is the root's first child, so the root's first rect is not.
    EXPECT_EQ(fillFromSheet("rect:first-child { fill: green }"), "<unset>");
}

TEST(SvgCssSelectors, UnsupportedSelectorIsCountedAndOnlyItIsDropped) {
    TestDocument doc;
    doc.addStyle("rect:hover, #r { fill: green }\n rect::before { stroke: red }\n"
                 "rect:nth-child(2), svg|rect, rect:not(.a), [x=1 i], #r\\.x { opacity: 0 }\n"
                 "rect, { stroke-width: 3 }");
    const uint32_t rect = doc.add(doc.root(), "rect", {{"id", "r"}, {"x", "1"}});
    const CascadeStats stats = doc.cascade();
    EXPECT_EQ(stats.unsupportedSelectors, 8u);
    EXPECT_EQ(stats.unsupportedAtRules, 0u);
    EXPECT_EQ(doc.property(rect, "fill"), "green");
    EXPECT_EQ(doc.property(rect, "stroke"), "<unset>");
    EXPECT_EQ(doc.property(rect, "opacity"), "<unset>");
    EXPECT_EQ(doc.property(rect, "stroke-width"), "3");
}

TEST(SvgCssSelectors, CompoundLimitIsEnforced) {
    const auto chain = [](size_t compounds, const char* declaration) {
        std::string selector;
        for (size_t i = 1; i < compounds; ++i)
            selector += "* ";
        return selector + "rect { " + declaration + " }";
    };
    EXPECT_EQ(fillFromSheet(chain(2, "fill: green")), "green");
    TestDocument doc;
    doc.addStyle(chain(kMaxSelectorCompounds, "fill: green"));
    doc.addStyle(chain(kMaxSelectorCompounds + 1, "stroke: red"));
    uint32_t parent = doc.root();
    for (size_t depth = 0; depth < kMaxSelectorCompounds; ++depth)
        parent = doc.add(parent, "g");
    const uint32_t rect = doc.add(parent, "rect");
    const CascadeStats stats = doc.cascade();
    EXPECT_EQ(stats.unsupportedSelectors, 1u);
    EXPECT_EQ(doc.property(rect, "fill"), "green");
    EXPECT_EQ(doc.property(rect, "stroke"), "<unset>");
}

TEST(SvgFonts, TheQueryCacheStaysBoundedAtItsLimitPlusOne) {
    // Every distinct font-family a document names is a query answered from memory after: a
    // long-lived daemon fed ever new names must not grow without bound.
    FontLibrary& fonts = FontLibrary::instance();
    for (size_t i = 0; i <= FontLibrary::kMaxQueries; ++i) {
        FontQuery query;
        query.families = {"No Such Family " + std::to_string(i), "serif"};
        fonts.match(query);
        EXPECT_LE(fonts.cachedQueries(), FontLibrary::kMaxQueries);
    }
    EXPECT_GE(fonts.cachedQueries(), 1u);
}

} // namespace
} // namespace tessera::import::svg
