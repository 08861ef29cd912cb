// The JSON reader rejects bad input with a located kParse (or the limit / validation error),
// never a crash or an exception.
#include "sample_lists.h"

#include "tessera/dl/json.h"

namespace tessera::dl {
namespace {

void expectReadError(std::string_view text, ErrorCode code, const std::string& fragment,
                     const Limits& limits = {}) {
    auto list = readJson(text, limits);
    ASSERT_FALSE(list.isOk()) << text;
    EXPECT_EQ(list.status().code(), code) << list.status().toString();
    EXPECT_NE(list.status().message().find(fragment), std::string::npos)
        << list.status().message() << "\nexpected fragment: " << fragment;
}

/// A document with one path "M 0 0 L 1 0 L 1 1 Z", a red paint, and `commands`.
std::string doc(const std::string& commands, const std::string& extra = "") {
    return R"({"tessera":1,"paths":["M 0 0 L 1 0 L 1 1 Z"],"paints":[{"color":[1,0,0]}],)" +
           extra + R"("commands":[)" + commands + "]}";
}

TEST(JsonErrors, TheHelperDocumentIsValid) {
    auto list = readJson(doc(R"({"op":"fillPath","path":0,"paint":0})"));
    ASSERT_TRUE(list.isOk()) << list.status().toString();
    EXPECT_EQ(list->mainCommands().size(), 1u);
}

TEST(JsonErrors, MalformedJson) {
    for (std::string_view text : {"", "{", "[1,2", R"({"tessera":1,})", "nul", R"({"a":1e999})",
                                  "{\"tessera\":1}\x01", "\"\xff\""})
        expectReadError(text, ErrorCode::kParse, "JSON:");
}

TEST(JsonErrors, DocumentShape) {
    expectReadError("[]", ErrorCode::kParse, "expected object");
    expectReadError("{}", ErrorCode::kParse, "tessera: missing key");
    expectReadError(R"({"tessera":2})", ErrorCode::kParse, "tessera: unsupported version 2");
    expectReadError(R"({"tessera":"1"})", ErrorCode::kParse, "tessera: expected unsigned integer");
    expectReadError(R"({"tessera":1,"pages":[]})", ErrorCode::kParse, "(top level): unknown key \"pages\"");
    expectReadError(R"({"tessera":1,"page":[0,0,1]})", ErrorCode::kParse, "page: expected array of 4 numbers");
    expectReadError(R"({"tessera":1,"commands":{}})", ErrorCode::kParse, "commands: expected array");
}

TEST(JsonErrors, DeepNestingIsRejectedNotACrash) {
    const std::string deep = std::string(100000, '[') + std::string(100000, ']');
    expectReadError(deep, ErrorCode::kParse, "expected object");
    expectReadError(R"({"tessera":1,"x":)" + deep + "}", ErrorCode::kParse, "unknown key \"x\"");
}

TEST(JsonErrors, WrongTypesNameTheirLocation) {
    expectReadError(doc(R"({"op":"fillPath","path":0,"paint":0},{"op":"fillPath","path":"0","paint":0})"),
                    ErrorCode::kParse, "commands[1].path: expected unsigned integer or null");
    expectReadError(doc(R"({"op":"fillPath","path":-1,"paint":0})"), ErrorCode::kParse,
                    "commands[0].path: expected unsigned integer");
    expectReadError(doc(R"({"op":"fillPath","path":0.5,"paint":0})"), ErrorCode::kParse,
                    "commands[0].path: expected unsigned integer");
    expectReadError(doc(R"({"op":"fillPath","path":4294967295,"paint":0})"), ErrorCode::kParse,
                    "commands[0].path: integer too large");
    expectReadError(doc("", R"("strokes":[{"width":"2"}],)"), ErrorCode::kParse,
                    "strokes[0].width: expected number");
    expectReadError(doc("", R"("groups":[{"isolated":1}],)"), ErrorCode::kParse,
                    "groups[0].isolated: expected true or false");
    expectReadError(doc("", R"("strokes":[{"width":1e39}],)"), ErrorCode::kParse,
                    "strokes[0].width: number out of float range");
    expectReadError(doc("", R"("transforms":[[1,0,0,1,0]],)"), ErrorCode::kParse,
                    "transforms[0]: expected array of 6 numbers");
    expectReadError(doc("", R"("images":[{"width":1,"height":1,"space":0,"pixels":[256]}],)"),
                    ErrorCode::kParse, "images[0].pixels[0]: expected a byte");
    expectReadError(doc("", R"("images":[{"width":1,"height":1,"base64":"AB="}],)"),
                    ErrorCode::kParse, "images[0].base64: malformed base64");
    expectReadError(doc("", R"("images":[{"width":1,"height":1,"base64":"A*A="}],)"),
                    ErrorCode::kParse, "malformed base64");
}

TEST(JsonErrors, UnknownNamesAndKeys) {
    expectReadError(doc(R"({"op":"fillRect","path":0,"paint":0})"), ErrorCode::kParse,
                    "commands[0].op: unknown name \"fillRect\"");
    expectReadError(doc(R"({"path":0,"paint":0})"), ErrorCode::kParse, "commands[0].op: missing key");
    expectReadError(doc(R"({"op":"fillPath","path":0,"paint":0,"rule":"winding"})"), ErrorCode::kParse,
                    "commands[0].rule: unknown name \"winding\"");
    expectReadError(doc(R"({"op":"fillPath","pth":0,"paint":0})"), ErrorCode::kParse,
                    "commands[0]: unknown key \"pth\"");
    expectReadError(doc(R"({"op":"fillPath","path":0,"paint":0,"group":0})"), ErrorCode::kParse,
                    "commands[0]: unknown key \"group\"");
    expectReadError(doc("", R"("strokes":[{"join":"pointy"}],)"), ErrorCode::kParse,
                    "strokes[0].join: unknown name");
    expectReadError(doc("", R"("groups":[{"blend":"add"}],)"), ErrorCode::kParse,
                    "groups[0].blend: unknown name \"add\"");
    expectReadError(doc("", R"("shadings":[{"kind":"conic"}],)"), ErrorCode::kParse,
                    "shadings[0].kind: unknown name");
    expectReadError(doc("", R"("colorSpaces":[{"colorants":["A"]}],)"), ErrorCode::kParse,
                    "colorSpaces[0].kind: missing key");
    // Compact and explicit float layouts do not mix.
    expectReadError(doc("", R"("floats":[1,0,0],)"), ErrorCode::kParse, "paints[0]: unknown key \"color\"");
}

TEST(JsonErrors, BadPathStrings) {
    const auto path = [](const std::string& d) {
        return R"({"tessera":1,"paths":[")" + d + R"("]})";
    };
    expectReadError(path("M 0"), ErrorCode::kParse, "paths[0]: at offset 3: expected a finite number");
    expectReadError(path("X 1 2"), ErrorCode::kParse, "paths[0]: at offset 0: expected M, L, Q, C or Z");
    expectReadError(path("M 1 2 L 3"), ErrorCode::kParse, "expected a finite number");
    expectReadError(path("M 1e99 0"), ErrorCode::kParse, "expected a finite number");
    expectReadError(path("M nan 0"), ErrorCode::kParse, "expected a finite number");
    expectReadError(path("M 1 2x"), ErrorCode::kParse, "at offset 5: expected a separator");
    expectReadError(path("m 1 2"), ErrorCode::kParse, "expected M, L, Q, C or Z");
    expectReadError(R"({"tessera":1,"paths":[7]})", ErrorCode::kParse, "paths[0]: expected path string");
    // Well-formed text, but a path must start with a move.
    expectReadError(path("L 1 2"), ErrorCode::kInvalidArgument, "path 0: first verb must be moveTo");
}

TEST(JsonErrors, ReaderChecksLimitsBeforeReading) {
    Limits l;
    l.maxCommands = 2;
    const std::string fill = R"({"op":"fillPath","path":0,"paint":0})";
    EXPECT_TRUE(readJson(doc(fill + "," + fill), l).isOk());
    expectReadError(doc(fill + "," + fill + "," + fill), ErrorCode::kLimitExceeded,
                    "maxCommands (2) exceeded: 3 entries in commands", l);
    l = {};
    l.maxResources = 1;
    expectReadError(doc("", R"("strokes":[{},{}],)"), ErrorCode::kLimitExceeded,
                    "maxResources (1) exceeded: 2 entries in strokes", l);
    l = {};
    l.maxDashes = 2;
    expectReadError(doc("", R"("strokes":[{"dashes":[1,2,3]}],)"), ErrorCode::kLimitExceeded,
                    "maxDashes (2) exceeded: 3 entries in strokes[0].dashes", l);
    l = {};
    l.maxImageBytes = 2;
    expectReadError(doc("", R"("images":[{"width":1,"height":1,"base64":"AAAA"}],)"),
                    ErrorCode::kLimitExceeded, "maxImageBytes (2) exceeded: 3 bytes in images[0].base64", l);
    l = {};
    l.maxVerbs = 3;
    expectReadError(doc(""), ErrorCode::kLimitExceeded, "maxVerbs (3) exceeded at paths[0]", l);
}

TEST(JsonErrors, ValidationErrorsPassThrough) {
    expectReadError(doc(R"({"op":"fillPath","path":3,"paint":0})"), ErrorCode::kInvalidArgument,
                    "command 0 (fillPath): path out of range");
    expectReadError(doc(R"({"op":"popClip"})"), ErrorCode::kUnbalanced, "command 0 (popClip)");
    expectReadError(doc(R"({"op":"beginGroup","group":null})"), ErrorCode::kInvalidArgument,
                    "command 0 (beginGroup): group out of range");
}

} // namespace
} // namespace tessera::dl
