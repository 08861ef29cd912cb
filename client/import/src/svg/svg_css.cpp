#include "svg_css.h"

#include <algorithm>
#include <array>
#include <compare>
#include <optional>

namespace tessera::import::svg {
namespace {

// ---------------------------------------------------------------------------------------------
// Text helpers

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f'; }
bool isDigit(char c) { return c >= '0' && c <= '9'; }
bool isLetter(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
/// CSS "name code point" (CSS Syntax 3, "Definitions"); every byte of a UTF-8 sequence is >= 0x80.
bool isNameChar(char c) {
    return isLetter(c) || isDigit(c) || c == '-' || c == '_' ||
           static_cast<unsigned char>(c) >= 0x80;
}
char lowerAscii(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }

std::string lowerAscii(std::string_view text) {
    std::string out(text);
    std::transform(out.begin(), out.end(), out.begin(), [](char c) { return lowerAscii(c); });
    return out;
}

bool equalsIgnoringAsciiCase(std::string_view a, std::string_view b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
               return lowerAscii(x) == lowerAscii(y);
           });
}

/// Index just past the string literal opening at text[start]; an unterminated string runs to
/// the end (CSS Syntax 3 "consume a string token" ends it at a newline, but it is invalid either
/// way).
size_t skipString(std::string_view text, size_t start) {
    const char quote = text[start];
    for (size_t i = start + 1; i < text.size(); ++i) {
        if (text[i] == '\\')
            ++i;
        else if (text[i] == quote)
            return i + 1;
    }
    return text.size();
}

/// The text with comments and the markup tokens a sheet may carry (`<![CDATA[`, `]]>`, and the
/// CDO/CDC tokens `<!--`, `-->` a top-level CSS rule list ignores) replaced by one space each;
/// string literals are kept as they are.
std::string withoutComments(std::string_view text) {
    static constexpr std::array<std::string_view, 4> kMarkers = {"<![CDATA[", "]]>", "<!--", "-->"};
    std::string out;
    out.reserve(text.size());
    size_t i = 0;
    while (i < text.size()) {
        if (text[i] == '"' || text[i] == '\'') {
            const size_t end = skipString(text, i);
            out.append(text.substr(i, end - i));
            i = end;
            continue;
        }
        if (text.substr(i, 2) == "/*") {
            const size_t close = text.find("*/", i + 2);
            i = close == std::string_view::npos ? text.size() : close + 2;
            out.push_back(' ');
            continue;
        }
        const auto marker = std::find_if(kMarkers.begin(), kMarkers.end(),
                                         [&](auto m) { return text.substr(i, m.size()) == m; });
        if (marker != kMarkers.end()) {
            i += marker->size();
            out.push_back(' ');
            continue;
        }
        out.push_back(text[i++]);
    }
    return out;
}

/// Index of the first character of `stops` at nesting depth 0 at or after `start`, stepping
/// over string literals and (), [] and {} blocks (CSS Syntax 3 "consume a simple block"); npos when
/// none.
size_t findTopLevel(std::string_view text, size_t start, std::string_view stops) {
    size_t depth = 0;
    for (size_t i = start; i < text.size();) {
        const char c = text[i];
        if (depth == 0 && stops.find(c) != std::string_view::npos) return i;
        if (c == '"' || c == '\'') {
            i = skipString(text, i);
            continue;
        }
        if (c == '(' || c == '[' || c == '{')
            ++depth;
        else if ((c == ')' || c == ']' || c == '}') && depth > 0)
            --depth;
        ++i;
    }
    return std::string_view::npos;
}

// ---------------------------------------------------------------------------------------------
// Declarations

/// A property name: an identifier (custom properties `--x` included), not starting with a digit.
bool isPropertyName(std::string_view name) {
    return !name.empty() && !isDigit(name.front()) &&
           std::all_of(name.begin(), name.end(), isNameChar);
}

/// Removes a trailing `! important` (ASCII case-insensitive) from `value`; true if it was there.
bool takeImportant(std::string_view& value) {
    const size_t bang = value.rfind('!');
    if (bang == std::string_view::npos ||
        !equalsIgnoringAsciiCase(trim(value.substr(bang + 1)), "important"))
        return false;
    value = trim(value.substr(0, bang));
    return true;
}

std::optional<Declaration> parseDeclaration(std::string_view text) {
    const size_t colon = text.find(':');
    if (colon == std::string_view::npos) return std::nullopt;
    const std::string_view name = trim(text.substr(0, colon));
    std::string_view value = trim(text.substr(colon + 1));
    const bool important = takeImportant(value);
    if (!isPropertyName(name) || value.empty()) return std::nullopt;
    return Declaration{lowerAscii(name), std::string(value), important};
}

/// parseDeclarations on text already without comments.
std::vector<Declaration> parseDeclarationList(std::string_view text) {
    std::vector<Declaration> declarations;
    size_t start = 0;
    while (start <= text.size()) {
        size_t end = findTopLevel(text, start, ";");
        if (end == std::string_view::npos) end = text.size();
        if (auto declaration = parseDeclaration(text.substr(start, end - start)))
            declarations.push_back(std::move(*declaration));
        start = end + 1;
    }
    return declarations;
}

// ---------------------------------------------------------------------------------------------
// Selectors (Selectors Level 4, the static subset)

enum class AttributeMatch { kExists, kEquals, kIncludes, kDashMatch, kPrefix, kSuffix, kSubstring };
enum class ConditionKind { kId, kClass, kAttribute, kFirstChild, kLastChild };

/// One simple selector other than a type: `#id` (the test [id=value]), `.class` ([class~=value]),
/// `[name op value]`, `:first-child` or `:last-child`.
struct Condition {
    ConditionKind kind = ConditionKind::kAttribute;
    AttributeMatch match = AttributeMatch::kExists;
    std::string name; ///< attribute tested
    std::string value;
};

/// `type#id.class[attr]:first-child`: all of it must hold for one element.
struct Compound {
    std::string type; ///< element local name; empty for `*` or none written
    std::vector<Condition> conditions;
};

enum class Combinator { kDescendant, kChild, kNextSibling, kLaterSibling };

/// Selectors 4 "calculating a selector's specificity" (a, b, c), compared lexicographically.
struct Specificity {
    uint32_t ids = 0;
    uint32_t classes = 0; ///< classes, attributes and pseudo-classes
    uint32_t types = 0;
    auto operator<=>(const Specificity&) const = default;
};

/// A complex selector: compounds left to right, combinators[i] between compounds i and i + 1.
struct Selector {
    std::vector<Compound> compounds;
    std::vector<Combinator> combinators;
    Specificity specificity;
};

/// A recursive-descent parser of one complex selector; any construct outside the supported
/// subset makes parse() answer nullopt.
class SelectorParser {
  public:
    explicit SelectorParser(std::string_view text) : mText(trim(text)) {}

    std::optional<Selector> parse() {
        Selector selector;
        while (true) {
            Compound compound;
            if (!parseCompound(compound)) return std::nullopt;
            selector.compounds.push_back(std::move(compound));
            const bool spaced = skipSpaces();
            if (atEnd()) break;
            const auto combinator = parseCombinator(spaced);
            if (!combinator) return std::nullopt; // a trailing one fails the next compound
            selector.combinators.push_back(*combinator);
        }
        if (selector.compounds.size() > kMaxSelectorCompounds) return std::nullopt;
        selector.specificity = specificityOf(selector);
        return selector;
    }

  private:
    bool atEnd() const { return mPos >= mText.size(); }
    char peek(size_t ahead = 0) const {
        return mPos + ahead < mText.size() ? mText[mPos + ahead] : '\0';
    }
    bool skipSpaces() {
        const size_t start = mPos;
        while (!atEnd() && isSpace(peek()))
            ++mPos;
        return mPos != start;
    }

    std::optional<Combinator> parseCombinator(bool spaced) {
        static constexpr std::string_view kSymbols = ">+~";
        static constexpr std::array<Combinator, 3> kCombinators = {
            Combinator::kChild, Combinator::kNextSibling, Combinator::kLaterSibling};
        const size_t symbol = kSymbols.find(peek());
        if (symbol == std::string_view::npos)
            return spaced ? std::optional(Combinator::kDescendant) : std::nullopt;
        ++mPos;
        skipSpaces();
        return kCombinators[symbol];
    }

    bool parseCompound(Compound& compound) {
        bool any = false;
        if (peek() == '*') {
            ++mPos;
            any = true;
        } else if (startsIdentifier()) {
            compound.type = parseName();
            any = true;
        }
        if (peek() == '|') return false; // namespace prefixes: unsupported
        while (!atEnd()) {
            const char c = peek();
            if (c != '#' && c != '.' && c != '[' && c != ':') break;
            if (!parseCondition(compound)) return false;
            any = true;
        }
        return any;
    }

    bool parseCondition(Compound& compound) {
        const char c = mText[mPos++];
        Condition condition;
        if (c == '[') {
            if (!parseAttribute(condition)) return false;
        } else if (c == ':') {
            if (!parsePseudoClass(condition)) return false;
        } else {
            // An id is a hash token: name characters, a leading digit allowed (lenient).
            if (c == '.' && !startsIdentifier()) return false;
            condition.value = parseName();
            if (condition.value.empty()) return false;
            condition.kind = c == '#' ? ConditionKind::kId : ConditionKind::kClass;
            condition.name = c == '#' ? "id" : "class";
            condition.match = c == '#' ? AttributeMatch::kEquals : AttributeMatch::kIncludes;
        }
        compound.conditions.push_back(std::move(condition));
        return true;
    }

    bool parseAttribute(Condition& condition) {
        skipSpaces();
        if (!startsIdentifier()) return false;
        condition.name = parseName();
        skipSpaces();
        if (peek() == ']') {
            ++mPos;
            return true;
        }
        static constexpr std::string_view kOperators = "~|^$*";
        static constexpr std::array<AttributeMatch, 5> kMatches = {
            AttributeMatch::kIncludes, AttributeMatch::kDashMatch, AttributeMatch::kPrefix,
            AttributeMatch::kSuffix, AttributeMatch::kSubstring};
        const size_t op = kOperators.find(peek());
        if (peek() == '=') {
            condition.match = AttributeMatch::kEquals;
            ++mPos;
        } else if (op != std::string_view::npos && peek(1) == '=') {
            condition.match = kMatches[op];
            mPos += 2;
        } else {
            return false;
        }
        skipSpaces();
        const bool quoted = peek() == '"' || peek() == '\'';
        auto value = quoted ? parseQuoted() : std::optional(parseName());
        if (!value || (!quoted && value->empty())) return false;
        condition.value = std::move(*value);
        skipSpaces();
        if (peek() != ']') return false; // includes the `i` / `s` flags: unsupported
        ++mPos;
        return true;
    }

    /// `:first-child` / `:last-child` (ASCII case-insensitive); any other pseudo-class, and
    /// every pseudo-element, is unsupported.
    bool parsePseudoClass(Condition& condition) {
        if (peek() == ':' || !startsIdentifier()) return false;
        const std::string name = lowerAscii(parseName());
        condition.kind = name == "first-child"  ? ConditionKind::kFirstChild
                         : name == "last-child" ? ConditionKind::kLastChild
                                                : ConditionKind::kAttribute;
        return condition.kind != ConditionKind::kAttribute && peek() != '(';
    }

    bool startsIdentifier() const {
        const char c = peek();
        if (c == '-') return isNameChar(peek(1)) && !isDigit(peek(1));
        return isLetter(c) || c == '_' || static_cast<unsigned char>(c) >= 0x80;
    }

    /// The name characters from here; empty when none. CSS escapes are not decoded: a backslash
    /// stops the name, so the selector fails to parse and counts as unsupported.
    std::string parseName() {
        const size_t start = mPos;
        while (!atEnd() && isNameChar(peek()))
            ++mPos;
        return std::string(mText.substr(start, mPos - start));
    }

    /// A string in quotes, without escapes (a backslash in it: unsupported, nullopt).
    std::optional<std::string> parseQuoted() {
        const char quote = mText[mPos++];
        const size_t close = mText.find(quote, mPos);
        if (close == std::string_view::npos) return std::nullopt;
        const std::string_view value = mText.substr(mPos, close - mPos);
        mPos = close + 1;
        if (value.find('\\') != std::string_view::npos) return std::nullopt;
        return std::string(value);
    }

    static Specificity specificityOf(const Selector& selector) {
        Specificity specificity;
        for (const Compound& compound : selector.compounds) {
            if (!compound.type.empty()) ++specificity.types;
            for (const Condition& condition : compound.conditions) {
                ++(condition.kind == ConditionKind::kId ? specificity.ids : specificity.classes);
            }
        }
        return specificity;
    }

    std::string_view mText;
    size_t mPos = 0;
};

// ---------------------------------------------------------------------------------------------
// Matching

/// What matching needs beyond the document: each element's position among its parent's
/// element children (0 for the root, which counts as its only child).
struct MatchContext {
    const Document& document;
    std::vector<uint32_t> siblingPosition;
};

MatchContext makeMatchContext(const Document& document) {
    MatchContext context{document, std::vector<uint32_t>(document.elements.size(), 0)};
    for (const Element& element : document.elements)
        for (size_t i = 0; i < element.children.size(); ++i)
            if (element.children[i] < context.siblingPosition.size())
                context.siblingPosition[element.children[i]] = static_cast<uint32_t>(i);
    return context;
}

bool containsWord(std::string_view list, std::string_view word) {
    if (word.empty() || std::any_of(word.begin(), word.end(), isSpace)) return false;
    size_t i = 0;
    while (i < list.size()) {
        while (i < list.size() && isSpace(list[i]))
            ++i;
        const size_t start = i;
        while (i < list.size() && !isSpace(list[i]))
            ++i;
        if (list.substr(start, i - start) == word) return true;
    }
    return false;
}

/// Selectors 4 "attribute selectors": the value tests; the substring forms never match an empty
/// value.
bool matchesAttributeValue(AttributeMatch match, std::string_view actual, std::string_view wanted) {
    switch (match) {
    case AttributeMatch::kExists: return true;
    case AttributeMatch::kEquals: return actual == wanted;
    case AttributeMatch::kIncludes: return containsWord(actual, wanted);
    case AttributeMatch::kDashMatch:
        return actual == wanted || (actual.size() > wanted.size() && actual.starts_with(wanted) &&
                                    actual[wanted.size()] == '-');
    case AttributeMatch::kPrefix: return !wanted.empty() && actual.starts_with(wanted);
    case AttributeMatch::kSuffix: return !wanted.empty() && actual.ends_with(wanted);
    case AttributeMatch::kSubstring:
        return !wanted.empty() && actual.find(wanted) != std::string_view::npos;
    }
    return false;
}

bool matchesCondition(const MatchContext& context, const Condition& condition, uint32_t index) {
    const Element& element = context.document.elements[index];
    const uint32_t position = context.siblingPosition[index];
    if (condition.kind == ConditionKind::kFirstChild) return position == 0;
    if (condition.kind == ConditionKind::kLastChild)
        return element.parent == kNoElement ||
               position + 1 == context.document.elements[element.parent].children.size();
    const std::string* actual = element.attribute(condition.name);
    return actual != nullptr && matchesAttributeValue(condition.match, *actual, condition.value);
}

bool matchesCompound(const MatchContext& context, const Compound& compound, uint32_t index) {
    if (!compound.type.empty() && context.document.elements[index].name != compound.type)
        return false;
    return std::all_of(compound.conditions.begin(), compound.conditions.end(),
                       [&](const Condition& c) { return matchesCondition(context, c, index); });
}

/// The next element a combinator moves to when matching right to left.
uint32_t nextCandidate(const MatchContext& context, uint32_t index, Combinator combinator) {
    const Element& element = context.document.elements[index];
    if (combinator == Combinator::kDescendant || combinator == Combinator::kChild)
        return element.parent;
    const uint32_t position = context.siblingPosition[index];
    if (element.parent == kNoElement || position == 0) return kNoElement;
    return context.document.elements[element.parent].children[position - 1];
}

/// How a failed match tells the combinators to its right whether trying another candidate
/// can help; this bounds descendant / sibling backtracking to linear work per combinator
/// (the scheme of WebKit's and Servo's selector matchers).
enum class MatchResult { kMatched, kRetryLaterSibling, kRetryDescendant, kNeverMatches };

MatchResult matchFrom(const MatchContext& context, const Selector& selector, size_t compound,
                      uint32_t index) {
    if (!matchesCompound(context, selector.compounds[compound], index))
        return MatchResult::kRetryLaterSibling;
    if (compound == 0) return MatchResult::kMatched;
    const Combinator combinator = selector.combinators[compound - 1];
    const bool sibling =
        combinator == Combinator::kNextSibling || combinator == Combinator::kLaterSibling;
    for (uint32_t candidate = nextCandidate(context, index, combinator); candidate != kNoElement;
         candidate = nextCandidate(context, candidate, combinator)) {
        const MatchResult result = matchFrom(context, selector, compound - 1, candidate);
        if (result == MatchResult::kMatched || result == MatchResult::kNeverMatches ||
            combinator == Combinator::kNextSibling)
            return result;
        if (combinator == Combinator::kChild) return MatchResult::kRetryDescendant;
        if (result == MatchResult::kRetryDescendant && combinator == Combinator::kLaterSibling)
            return result;
    }
    return sibling ? MatchResult::kRetryDescendant : MatchResult::kNeverMatches;
}

// ---------------------------------------------------------------------------------------------
// Style sheets

struct StyleRule {
    std::vector<Selector> selectors; ///< the supported selectors of the rule's list
    std::vector<Declaration> declarations;
};

/// Splits a selector list at its top-level commas and adds the rule if any selector is supported.
void addRule(std::string_view prelude, std::string_view block, std::vector<StyleRule>& rules,
             CascadeStats& stats) {
    StyleRule rule;
    size_t start = 0;
    while (start <= prelude.size()) {
        size_t end = findTopLevel(prelude, start, ",");
        if (end == std::string_view::npos) end = prelude.size();
        if (auto selector = SelectorParser(prelude.substr(start, end - start)).parse())
            rule.selectors.push_back(std::move(*selector));
        else
            ++stats.unsupportedSelectors;
        start = end + 1;
    }
    if (rule.selectors.empty()) return;
    rule.declarations = parseDeclarationList(block);
    rules.push_back(std::move(rule));
}

/// Index just past the at-rule starting at text[start]: its `;`, or its `{}` block.
size_t skipAtRule(std::string_view text, size_t start) {
    const size_t stop = findTopLevel(text, start, ";{");
    if (stop == std::string_view::npos) return text.size();
    if (text[stop] == ';') return stop + 1;
    const size_t close = findTopLevel(text, stop + 1, "}");
    return close == std::string_view::npos ? text.size() : close + 1;
}

/// Parses a sheet's rules (CSS Syntax 3 "consume a list of rules") onto `rules`.
void parseStyleSheet(std::string_view sheet, std::vector<StyleRule>& rules, CascadeStats& stats) {
    const std::string clean = withoutComments(sheet);
    const std::string_view text = clean;
    size_t pos = 0;
    while (true) {
        while (pos < text.size() && isSpace(text[pos]))
            ++pos;
        if (pos >= text.size()) return;
        if (text[pos] == '@') {
            ++stats.unsupportedAtRules;
            pos = skipAtRule(text, pos);
            continue;
        }
        const size_t open = findTopLevel(text, pos, "{");
        if (open == std::string_view::npos) return; // a trailing prelude without a block
        size_t close = findTopLevel(text, open + 1, "}");
        if (close == std::string_view::npos) close = text.size();
        addRule(text.substr(pos, open - pos), text.substr(open + 1, close - open - 1), rules,
                stats);
        pos = close + 1;
    }
}

bool isCssStyleElement(const Element& element) {
    if (element.foreign || element.name != "style") return false;
    const std::string* type = element.attribute("type");
    return type == nullptr || type->empty() || equalsIgnoringAsciiCase(*type, "text/css");
}

/// Element indices in document (pre-)order from the root; elements the root does not reach
/// follow in index order so that every element is cascaded.
std::vector<uint32_t> documentOrder(const Document& document) {
    const size_t count = document.elements.size();
    std::vector<uint32_t> order;
    order.reserve(count);
    std::vector<bool> seen(count, false);
    std::vector<uint32_t> stack;
    if (document.root < count) stack.push_back(document.root);
    while (!stack.empty()) {
        const uint32_t index = stack.back();
        stack.pop_back();
        if (seen[index]) continue;
        seen[index] = true;
        order.push_back(index);
        const auto& children = document.elements[index].children;
        for (auto child = children.rbegin(); child != children.rend(); ++child)
            if (*child < count && !seen[*child]) stack.push_back(*child);
    }
    for (uint32_t index = 0; index < count; ++index)
        if (!seen[index]) order.push_back(index);
    return order;
}

// ---------------------------------------------------------------------------------------------
// Cascade

struct MatchedRule {
    Specificity specificity; ///< of the rule's most specific matching selector
    const StyleRule* rule = nullptr;
};

/// The rules matching element `index`, lowest precedence first (specificity, then order).
std::vector<MatchedRule> matchingRules(const MatchContext& context,
                                       const std::vector<StyleRule>& rules, uint32_t index) {
    std::vector<MatchedRule> matched;
    for (const StyleRule& rule : rules) {
        std::optional<Specificity> best;
        for (const Selector& selector : rule.selectors)
            if (matchFrom(context, selector, selector.compounds.size() - 1, index) ==
                    MatchResult::kMatched &&
                (!best || selector.specificity > *best))
                best = selector.specificity;
        if (best) matched.push_back({*best, &rule});
    }
    std::stable_sort(matched.begin(), matched.end(),
                     [](const auto& x, const auto& y) { return x.specificity < y.specificity; });
    return matched;
}

using PropertyMap = std::map<std::string, std::string, std::less<>>;

void applyDeclaration(const Declaration& declaration, PropertyMap& properties) {
    if (declaration.name == "marker") {
        for (const char* longhand : {"marker-start", "marker-mid", "marker-end"})
            properties[longhand] = declaration.value;
        return;
    }
    properties[declaration.name] = declaration.value;
}

void cascadeElement(const MatchContext& context, const std::vector<StyleRule>& rules,
                    uint32_t index, PropertyMap& properties) {
    const Element& element = context.document.elements[index];
    properties.clear();
    for (const auto& [name, value] : element.attributes)
        if (isPresentationAttribute(name)) properties[name] = std::string(trim(value));
    const std::vector<MatchedRule> matched = matchingRules(context, rules, index);
    const std::string* style = element.attribute("style");
    const std::vector<Declaration> inlineDeclarations =
        style ? parseDeclarations(*style) : std::vector<Declaration>{};
    for (const bool important : {false, true}) {
        for (const MatchedRule& match : matched)
            for (const Declaration& declaration : match.rule->declarations)
                if (declaration.important == important) applyDeclaration(declaration, properties);
        for (const Declaration& declaration : inlineDeclarations)
            if (declaration.important == important) applyDeclaration(declaration, properties);
    }
}

/// Sorted, so that isPresentationAttribute is a binary search.
// Left unformatted: clang-format would give each name a line of its own.
// clang-format off
constexpr std::string_view kPresentationAttributes[] = {
    "alignment-baseline", "baseline-shift", "clip", "clip-path", "clip-rule", "color",
    "color-interpolation", "color-interpolation-filters", "color-profile", "color-rendering",
    "cursor", "direction", "display", "dominant-baseline", "enable-background", "fill",
    "fill-opacity", "fill-rule", "filter", "flood-color", "flood-opacity", "font-family",
    "font-feature-settings", "font-kerning", "font-optical-sizing", "font-size",
    "font-size-adjust", "font-stretch", "font-style", "font-variant", "font-variant-caps",
    "font-variant-east-asian", "font-variant-ligatures", "font-variant-numeric",
    "font-variant-position", "font-variation-settings", "font-weight",
    "glyph-orientation-horizontal", "glyph-orientation-vertical", "image-rendering",
    "kerning", "letter-spacing", "lighting-color", "line-height", "marker-end",
    "marker-mid", "marker-start", "mask", "mask-type", "opacity", "overflow",
    "paint-order", "pointer-events", "shape-rendering", "stop-color", "stop-opacity", "stroke",
    "stroke-dasharray", "stroke-dashoffset", "stroke-linecap", "stroke-linejoin",
    "stroke-miterlimit", "stroke-opacity", "stroke-width", "text-anchor", "text-decoration",
    "text-decoration-color", "text-decoration-line", "text-decoration-style",
    "text-orientation", "text-overflow", "text-rendering", "transform-origin", "unicode-bidi",
    "vector-effect", "visibility", "white-space", "word-spacing", "writing-mode",
};
// clang-format on
static_assert(std::is_sorted(std::begin(kPresentationAttributes),
                             std::end(kPresentationAttributes)));

} // namespace

bool isPresentationAttribute(std::string_view name) {
    return std::binary_search(std::begin(kPresentationAttributes),
                              std::end(kPresentationAttributes), name);
}

std::vector<Declaration> parseDeclarations(std::string_view text) {
    return parseDeclarationList(withoutComments(text));
}

CascadeStats applyCascade(Document& document) {
    CascadeStats stats;
    const std::vector<uint32_t> order = documentOrder(document);
    std::vector<StyleRule> rules;
    for (const uint32_t index : order)
        if (isCssStyleElement(document.elements[index]))
            parseStyleSheet(document.elements[index].text, rules, stats);
    const MatchContext context = makeMatchContext(document);
    for (const uint32_t index : order) {
        PropertyMap properties;
        cascadeElement(context, rules, index, properties);
        document.elements[index].properties = std::move(properties);
    }
    return stats;
}

} // namespace tessera::import::svg
