#include "egl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <cstring>
#include <mutex>
#include <spdlog/spdlog.h>
#include <vector>

namespace tessera::gpu {
namespace {

bool hasWord(const char* list, const char* word) {
    if (list == nullptr) return false;
    const size_t n = std::strlen(word);
    for (const char* p = list; (p = std::strstr(p, word)) != nullptr; p += n)
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
    return false;
}

std::string eglErrorText(const char* what) {
    char code[16];
    std::snprintf(code, sizeof code, "0x%04x", unsigned(eglGetError()));
    return std::string(what) + " failed (EGL error " + code + ")";
}

template <typename F> F eglProc(const char* name) {
    return reinterpret_cast<F>(eglGetProcAddress(name));
}

/// One display per (platform, device) per process: EGL hands out the same EGLDisplay for the
/// same arguments, and eglTerminate would end every context on it, so the last owner ends it.
std::mutex gDisplaysMutex;
std::vector<std::weak_ptr<EglDisplay>> gDisplays;

void APIENTRY debugCallback(GLenum, GLenum type, GLuint id, GLenum severity, GLsizei,
                            const GLchar* message, const void*) {
    if (severity == GL_DEBUG_SEVERITY_NOTIFICATION) return;
    const bool error = type == GL_DEBUG_TYPE_ERROR || severity == GL_DEBUG_SEVERITY_HIGH;
    if (error)
        spdlog::warn("GL debug {}: {}", id, message);
    else
        spdlog::debug("GL debug {}: {}", id, message);
}

bool isSoftwareRenderer(const std::string& renderer) {
    for (const char* name : {"llvmpipe", "softpipe", "SwiftShader", "swrast", "lavapipe"})
        if (renderer.find(name) != std::string::npos) return true;
    return false;
}

} // namespace

const char* devicePreferenceName(DevicePreference preference) {
    switch (preference) {
    case DevicePreference::kAuto: return "auto";
    case DevicePreference::kHardware: return "hardware";
    case DevicePreference::kSoftware: return "software";
    }
    return "?";
}

Result<DevicePreference> parseDevicePreference(std::string_view text) {
    if (text == "auto") return DevicePreference::kAuto;
    if (text == "hardware") return DevicePreference::kHardware;
    if (text == "software") return DevicePreference::kSoftware;
    return Status(ErrorCode::kInvalidArgument,
                  "unknown GPU device '" + std::string(text) + "' (auto, hardware, software)");
}

bool EglDisplay::hasExtension(const char* name) const { return hasWord(mExtensions.c_str(), name); }

Result<std::shared_ptr<EglDisplay>> EglDisplay::open(DevicePreference preference) {
    const char* clientExtensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (clientExtensions == nullptr)
        return Status(ErrorCode::kUnsupported, "EGL has no client extensions (EGL 1.5 or "
                                               "EGL_EXT_client_extensions is needed)");
    auto getPlatformDisplay = eglProc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
    if (getPlatformDisplay == nullptr)
        return Status(ErrorCode::kUnsupported, "EGL_EXT_platform_base is missing");

    // Candidates in order: hardware devices, then (unless only hardware will do) surfaceless.
    struct Candidate {
        EGLenum platform;
        void* native;
        const char* name;
        bool hardware;
    };
    std::vector<Candidate> candidates;
    std::string tried;
    if (preference != DevicePreference::kSoftware &&
        hasWord(clientExtensions, "EGL_EXT_device_enumeration") &&
        hasWord(clientExtensions, "EGL_EXT_platform_device")) {
        auto queryDevices = eglProc<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
        auto queryDeviceString = eglProc<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
        EGLDeviceEXT devices[16];
        EGLint count = 0;
        if (queryDevices && queryDeviceString && queryDevices(16, devices, &count)) {
            for (EGLint i = 0; i < count; ++i) {
                const char* ext = queryDeviceString(devices[i], EGL_EXTENSIONS);
                if (hasWord(ext, "EGL_MESA_device_software")) continue;
                candidates.push_back({EGL_PLATFORM_DEVICE_EXT, devices[i], "device", true});
            }
        }
        if (candidates.empty()) tried += "no hardware EGL device; ";
    } else if (preference != DevicePreference::kSoftware) {
        tried += "no EGL_EXT_device_enumeration; ";
    }
    if (preference != DevicePreference::kHardware) {
        if (hasWord(clientExtensions, "EGL_MESA_platform_surfaceless"))
            candidates.push_back(
                {EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, "surfaceless", false});
        else
            tried += "no EGL_MESA_platform_surfaceless; ";
    }

    for (const Candidate& c : candidates) {
        EGLDisplay display = getPlatformDisplay(c.platform, c.native, nullptr);
        if (display == EGL_NO_DISPLAY) {
            tried += eglErrorText(c.name) + "; ";
            continue;
        }
        std::lock_guard lock(gDisplaysMutex);
        for (const auto& weak : gDisplays)
            if (auto shared = weak.lock(); shared && shared->mDisplay == display) return shared;
        EGLint major = 0, minor = 0;
        if (!eglInitialize(display, &major, &minor)) {
            tried += eglErrorText((std::string("eglInitialize on ") + c.name).c_str()) + "; ";
            continue;
        }
        std::shared_ptr<EglDisplay> opened(new EglDisplay());
        opened->mDisplay = display;
        opened->mPlatform = c.name;
        opened->mHardware = c.hardware;
        const char* ext = eglQueryString(display, EGL_EXTENSIONS);
        opened->mExtensions = ext ? ext : "";
        std::erase_if(gDisplays, [](const auto& w) { return w.expired(); });
        gDisplays.push_back(opened);
        return opened;
    }
    if (!tried.empty()) tried.resize(tried.size() - 2);
    return Status(ErrorCode::kUnsupported, std::string("no usable EGL display for GPU device '") +
                                               devicePreferenceName(preference) + "'" +
                                               (tried.empty() ? "" : " (" + tried + ")"));
}

EglDisplay::~EglDisplay() {
    if (mDisplay != nullptr) eglTerminate(mDisplay);
}

Result<std::unique_ptr<GlContext>> GlContext::create(std::shared_ptr<EglDisplay> display,
                                                     bool debug) {
    EGLDisplay dpy = display->handle();
    if (!eglBindAPI(EGL_OPENGL_API))
        return Status(ErrorCode::kUnsupported, eglErrorText("eglBindAPI(EGL_OPENGL_API)"));
    EGLConfig config = EGL_NO_CONFIG_KHR;
    if (!display->hasExtension("EGL_KHR_no_config_context")) {
        const EGLint attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                  EGL_OPENGL_BIT, EGL_NONE};
        EGLint count = 0;
        if (!eglChooseConfig(dpy, attribs, &config, 1, &count) || count == 0)
            return Status(ErrorCode::kUnsupported, "no EGL config renders OpenGL");
    }
    // Reset notification: EGL 1.5's attribute for desktop GL (the EXT one is for GLES on some
    // drivers). A driver that rejects it gets a context without it, and health() then only
    // reports simulated losses.
    auto attempt = [&](bool robust, bool withDebug) {
        std::vector<EGLint> attribs = {
            EGL_CONTEXT_MAJOR_VERSION,       4,
            EGL_CONTEXT_MINOR_VERSION,       5,
            EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT};
        if (robust) {
            attribs.push_back(EGL_CONTEXT_OPENGL_RESET_NOTIFICATION_STRATEGY);
            attribs.push_back(EGL_LOSE_CONTEXT_ON_RESET);
        }
        if (withDebug) {
            attribs.push_back(EGL_CONTEXT_OPENGL_DEBUG);
            attribs.push_back(EGL_TRUE);
        }
        attribs.push_back(EGL_NONE);
        return eglCreateContext(dpy, config, EGL_NO_CONTEXT, attribs.data());
    };
    bool robust = display->hasExtension("EGL_EXT_create_context_robustness");
    EGLContext context = attempt(robust, debug);
    if (context == EGL_NO_CONTEXT && robust) {
        robust = false;
        context = attempt(false, debug);
    }
    if (context == EGL_NO_CONTEXT && debug) context = attempt(false, false);
    if (context == EGL_NO_CONTEXT)
        return Status(ErrorCode::kUnsupported,
                      eglErrorText("eglCreateContext (desktop OpenGL 4.5 core)"));
    std::unique_ptr<GlContext> made(new GlContext());
    made->mDisplay = std::move(display);
    made->mContext = context;
    made->mRobust = robust;
    if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, context))
        return Status(ErrorCode::kInternal, eglErrorText("eglMakeCurrent"));
    if (const char* missing = made->mGl.load(eglGetProcAddress))
        return Status(ErrorCode::kUnsupported,
                      std::string("the GL driver does not give ") + missing);
    made->readInfo();
    if (debug) {
        made->mGl.Enable(GL_DEBUG_OUTPUT);
        made->mGl.DebugMessageCallback(debugCallback, nullptr);
    }
    return made;
}

void GlContext::readInfo() {
    const GlApi& gl = mGl;
    auto str = [&](GLenum name) {
        const GLubyte* s = gl.GetString(name);
        return std::string(s ? reinterpret_cast<const char*>(s) : "");
    };
    auto integer = [&](GLenum name) {
        GLint v = 0;
        gl.GetIntegerv(name, &v);
        return uint32_t(v < 0 ? 0 : v);
    };
    mInfo.platform = mDisplay->platform();
    mInfo.vendor = str(GL_VENDOR);
    mInfo.renderer = str(GL_RENDERER);
    mInfo.glVersion = str(GL_VERSION);
    mInfo.glslVersion = str(GL_SHADING_LANGUAGE_VERSION);
    mInfo.hardware = mDisplay->hardwareDevice() && !isSoftwareRenderer(mInfo.renderer);
    mInfo.robustness = mRobust;
    mInfo.extensionCount = integer(GL_NUM_EXTENSIONS);
    for (uint32_t i = 0; i < mInfo.extensionCount; ++i) {
        const char* e = reinterpret_cast<const char*>(gl.GetStringi(GL_EXTENSIONS, i));
        if (e == nullptr) continue;
        if (std::strcmp(e, "GL_KHR_blend_equation_advanced") == 0) mInfo.advancedBlend = true;
        if (std::strcmp(e, "GL_EXT_shader_framebuffer_fetch") == 0) mInfo.framebufferFetch = true;
    }
    mInfo.maxSamples = integer(GL_MAX_SAMPLES);
    mInfo.maxColorAttachments = integer(GL_MAX_COLOR_ATTACHMENTS);
    mInfo.maxDrawBuffers = integer(GL_MAX_DRAW_BUFFERS);
    mInfo.maxTextureSize = integer(GL_MAX_TEXTURE_SIZE);
    mInfo.maxArrayLayers = integer(GL_MAX_ARRAY_TEXTURE_LAYERS);
    mInfo.programBinaryFormats = integer(GL_NUM_PROGRAM_BINARY_FORMATS);
}

GlContext::~GlContext() {
    if (mContext == nullptr) return;
    EGLDisplay dpy = mDisplay->handle();
    if (eglGetCurrentContext() == mContext)
        eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(dpy, mContext);
}

Status GlContext::makeCurrent() {
    if (eglGetCurrentContext() == mContext) return Status::ok();
    if (!eglMakeCurrent(mDisplay->handle(), EGL_NO_SURFACE, EGL_NO_SURFACE, mContext))
        return {ErrorCode::kInternal, eglErrorText("eglMakeCurrent")};
    return Status::ok();
}

void GlContext::release() {
    if (eglGetCurrentContext() == mContext)
        eglMakeCurrent(mDisplay->handle(), EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

Status GlContext::health() {
    if (mSimulatedLoss) return {ErrorCode::kInternal, "GPU context lost (simulated reset)"};
    if (!mRobust) return Status::ok();
    const GLenum reset = mGl.GetGraphicsResetStatus();
    if (reset == GL_NO_ERROR) return Status::ok();
    const char* why = reset == GL_GUILTY_CONTEXT_RESET     ? "caused by this context"
                      : reset == GL_INNOCENT_CONTEXT_RESET ? "caused elsewhere"
                                                           : "cause unknown";
    return {ErrorCode::kInternal, std::string("GPU context lost (reset, ") + why + ")"};
}

} // namespace tessera::gpu
