#include "programs.h"

#include "shader_sources.h"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>
#include <unistd.h>
#include <vector>

namespace tessera::gpu {
namespace {

constexpr const char* kVersion = "#version 450 core\n";

uint64_t fnv1a(std::string_view text, uint64_t h = 1469598103934665603ull) {
    for (unsigned char c : text)
        h = (h ^ c) * 1099511628211ull;
    return h;
}

/// The info log of a shader (GetShaderiv, GetShaderInfoLog) or a program (the Program pair).
template <typename Query, typename Read>
std::string infoLog(Query query, Read read, GLuint object) {
    GLint length = 0;
    query(object, GL_INFO_LOG_LENGTH, &length);
    std::string log(size_t(std::max(length, 1)), '\0');
    read(object, length, nullptr, log.data());
    return log;
}
std::string shaderLog(const GlApi& gl, GLuint shader) {
    return infoLog(gl.GetShaderiv, gl.GetShaderInfoLog, shader);
}
std::string programLog(const GlApi& gl, GLuint program) {
    return infoLog(gl.GetProgramiv, gl.GetProgramInfoLog, program);
}

Result<GLuint> compile(const GlApi& gl, GLenum stage, const char* name, const char* defines,
                       const char* source) {
    const GLuint shader = gl.CreateShader(stage);
    const char* parts[] = {kVersion, defines, source};
    gl.ShaderSource(shader, 3, parts, nullptr);
    gl.CompileShader(shader);
    GLint ok = GL_FALSE;
    gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (ok != GL_TRUE) {
        std::string log = shaderLog(gl, shader);
        gl.DeleteShader(shader);
        return Status(ErrorCode::kInternal,
                      std::string("GLSL ") + (stage == GL_VERTEX_SHADER ? "vertex" : "fragment") +
                          " shader of program '" + name + "' did not compile: " + log);
    }
    return shader;
}

void locate(const GlApi& gl, Program& p) {
    static constexpr const char* kNames[size_t(U::kCount)] = {"uDevice",       "uRect",
                                                              "uDepth",        "uColor",
                                                              "uLayers",       "uFirstLayer",
                                                              "uLayerCount",   "uOpacity",
                                                              "uComplemented", "uPaint",
                                                              "uOrigin",       "uMax",
                                                              "uTexels",       "uTexSize",
                                                              "uToTexelX",     "uToTexelY",
                                                              "uFilter",       "uShadingKind",
                                                              "uToShadingX",   "uToShadingY",
                                                              "uCoords0",      "uCoords1",
                                                              "uExtend",       "uHasBBox",
                                                              "uBBox",         "uToDomainX",
                                                              "uToDomainY",    "uDomain",
                                                              "uBackdrop",     "uBlend",
                                                              "uInks",         "uMask",
                                                              "uMaskKind",     "uHasTransfer",
                                                              "uTransfer",     "uClearBackdrop",
                                                              "uNonIsolated",  "uGroupAlpha",
                                                              "uKeepInks",     "uAliasCoverage",
                                                              "uHasFunction",  "uTableDomain",
                                                              "uGroupShape",   "uKnockoutShape",
                                                              "uShapeOnly",    "uKeepFromCurrent",
                                                              "uCurrent"};
    static_assert(kNames[size_t(U::kCount) - 1] != nullptr, "a uniform of U has no name");
    for (size_t i = 0; i < size_t(U::kCount); ++i)
        p.at[i] = gl.GetUniformLocation(p.id, kNames[i]);
}

} // namespace

Status Programs::build(const GlApi& gl, const std::string& cacheDir, const std::string& driverId,
                       bool binaries) {
    mCacheDir = cacheDir;
    mDriverId = driverId;
    mBinaries = binaries && !cacheDir.empty();
    cacheHits = compiled = 0; // of this build: a context made anew builds again
    using namespace shaders;
    // paint.frag and composite.frag start with what they share (layers.glsl).
    const std::string paintSource = std::string(k_layers_glsl) + k_paint_frag;
    const std::string compositeSource = std::string(k_layers_glsl) + k_composite_frag;
    const std::string meshSource = std::string(k_layers_glsl) + k_mesh_frag;
    const char* paintFrag = paintSource.c_str();
    const char* compositeFrag = compositeSource.c_str();
    constexpr const char* kMs = "#define MULTISAMPLE 1\n";
    constexpr const char* kBlend = "#define BLEND 1\n";
    constexpr const char* kBlendMs = "#define BLEND 1\n#define MULTISAMPLE 1\n";
    TESSERA_RETURN_IF_ERROR(link(gl, path, "path", k_path_vert, k_empty_frag, ""));
    TESSERA_RETURN_IF_ERROR(link(gl, rectStencil, "rect-stencil", k_rect_vert, k_empty_frag, ""));
    TESSERA_RETURN_IF_ERROR(link(gl, paint, "paint", k_rect_vert, paintFrag, ""));
    TESSERA_RETURN_IF_ERROR(link(gl, paintBlend, "paint-blend", k_rect_vert, paintFrag, kBlend));
    TESSERA_RETURN_IF_ERROR(
        link(gl, paintBlendMs, "paint-blend-ms", k_rect_vert, paintFrag, kBlendMs));
    TESSERA_RETURN_IF_ERROR(
        link(gl, paintAliased, "paint-aliased", k_rect_vert, paintFrag, "#define ALIASED 1\n"));
    TESSERA_RETURN_IF_ERROR(link(gl, paintBlendAliased, "paint-blend-aliased", k_rect_vert,
                                 paintFrag, "#define BLEND 1\n#define ALIASED 1\n"));
    TESSERA_RETURN_IF_ERROR(link(gl, paintBlendMsAliased, "paint-blend-ms-aliased", k_rect_vert,
                                 paintFrag,
                                 "#define BLEND 1\n#define MULTISAMPLE 1\n#define ALIASED 1\n"));
    TESSERA_RETURN_IF_ERROR(link(gl, composite, "composite", k_rect_vert, compositeFrag, ""));
    TESSERA_RETURN_IF_ERROR(link(gl, compositeMs, "composite-ms", k_rect_vert, compositeFrag, kMs));
    TESSERA_RETURN_IF_ERROR(
        link(gl, compositeBlend, "composite-blend", k_rect_vert, compositeFrag, kBlend));
    TESSERA_RETURN_IF_ERROR(
        link(gl, compositeBlendMs, "composite-blend-ms", k_rect_vert, compositeFrag, kBlendMs));
    TESSERA_RETURN_IF_ERROR(link(gl, mesh, "mesh", k_mesh_vert, meshSource.c_str(), ""));
    return Status::ok();
}

Status Programs::link(const GlApi& gl, Program& program, const char* name, const char* vertex,
                      const char* fragment, const char* defines) {
    program.id = gl.CreateProgram();
    // The cache key covers the driver and every byte of the sources: a new driver or an edited
    // shader never loads a stale binary.
    std::filesystem::path cached;
    if (mBinaries) {
        uint64_t key = fnv1a(mDriverId);
        for (const char* part : {name, defines, vertex, fragment})
            key = fnv1a(part, key);
        char file[64];
        std::snprintf(file, sizeof file, "%s-%016llx.bin", name, (unsigned long long)key);
        cached = std::filesystem::path(mCacheDir) / file;
        std::ifstream in(cached, std::ios::binary);
        std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
        if (bytes.size() > sizeof(GLenum)) {
            GLenum format = 0;
            std::memcpy(&format, bytes.data(), sizeof format);
            gl.ProgramBinary(program.id, format, bytes.data() + sizeof format,
                             GLsizei(bytes.size() - sizeof format));
            GLint ok = GL_FALSE;
            gl.GetProgramiv(program.id, GL_LINK_STATUS, &ok);
            if (ok == GL_TRUE) {
                ++cacheHits;
                locate(gl, program);
                return Status::ok();
            }
        }
    }
    auto vs = compile(gl, GL_VERTEX_SHADER, name, defines, vertex);
    if (!vs) return vs.status();
    auto fs = compile(gl, GL_FRAGMENT_SHADER, name, defines, fragment);
    if (!fs) {
        gl.DeleteShader(*vs);
        return fs.status();
    }
    gl.AttachShader(program.id, *vs);
    gl.AttachShader(program.id, *fs);
    if (mBinaries) gl.ProgramParameteri(program.id, GL_PROGRAM_BINARY_RETRIEVABLE_HINT, GL_TRUE);
    gl.LinkProgram(program.id);
    gl.DeleteShader(*vs);
    gl.DeleteShader(*fs);
    GLint ok = GL_FALSE;
    gl.GetProgramiv(program.id, GL_LINK_STATUS, &ok);
    if (ok != GL_TRUE)
        return {ErrorCode::kInternal, std::string("GLSL program '") + name +
                                          "' did not link: " + programLog(gl, program.id)};
    ++compiled;
    locate(gl, program);
    if (mBinaries) {
        GLint length = 0;
        gl.GetProgramiv(program.id, GL_PROGRAM_BINARY_LENGTH, &length);
        if (length > 0) {
            std::vector<char> bytes(sizeof(GLenum) + size_t(length));
            GLenum format = 0;
            gl.GetProgramBinary(program.id, length, nullptr, &format, bytes.data() + sizeof format);
            std::memcpy(bytes.data(), &format, sizeof format);
            // Written beside, then renamed: a concurrent start never reads half a file. A cache
            // that cannot be written only costs the next start a compile.
            std::error_code ec;
            std::filesystem::create_directories(mCacheDir, ec);
            const std::filesystem::path temp =
                cached.string() + ".tmp." + std::to_string(::getpid()) + "." +
                std::to_string(std::hash<std::thread::id>()(std::this_thread::get_id()));
            std::ofstream out(temp, std::ios::binary);
            out.write(bytes.data(), std::streamsize(bytes.size()));
            out.close();
            if (out) std::filesystem::rename(temp, cached, ec);
        }
    }
    return Status::ok();
}

void Programs::release(const GlApi& gl) {
    for (Program* p : {&path, &rectStencil, &paint, &paintBlend, &paintBlendMs, &paintAliased,
                       &paintBlendAliased, &paintBlendMsAliased, &composite, &compositeMs,
                       &compositeBlend, &compositeBlendMs, &mesh}) {
        if (p->id != 0) gl.DeleteProgram(p->id);
        *p = Program{};
    }
}

} // namespace tessera::gpu
