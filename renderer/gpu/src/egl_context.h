#pragma once
/// \file
/// EGL: the display the GPU backend renders on and one desktop OpenGL 4.5 core context per GPU
/// worker. The only files of the project that include EGL (DESIGN: dependencies).
///
/// Display selection (DESIGN: GPU backend): the devices of EGL_EXT_device_enumeration, a hardware
/// one first (a device without EGL_MESA_device_software, opened through
/// EGL_EXT_platform_device), else Mesa's surfaceless platform (llvmpipe). Contexts have no
/// surface and no config (EGL_KHR_no_config_context; else a pbuffer-capable config), reset
/// notification when EGL_EXT_create_context_robustness is offered, and a KHR_debug callback into
/// the log when asked.

#include "gl_api.h"
#include "tessera/dl/status.h"
#include "tessera/gpu/gpu_renderer.h"

#include <memory>
#include <string>

namespace tessera::gpu {

/// An initialized EGL display, shared by every context made on it; terminated with the last.
class EglDisplay {
  public:
    /// Opens the display `preference` asks for. Errors: kUnsupported (no EGL, no device of the
    /// kind asked for), kInternal (initialization failed), each naming what was tried.
    static Result<std::shared_ptr<EglDisplay>> open(DevicePreference preference);
    ~EglDisplay();
    EglDisplay(const EglDisplay&) = delete;
    EglDisplay& operator=(const EglDisplay&) = delete;

    void* handle() const { return mDisplay; }
    /// "device" (EGL_EXT_platform_device) or "surfaceless" (EGL_MESA_platform_surfaceless).
    const std::string& platform() const { return mPlatform; }
    /// The EGL device is not a software rasterizer (no EGL_MESA_device_software).
    bool hardwareDevice() const { return mHardware; }
    bool hasExtension(const char* name) const;

  private:
    EglDisplay() = default;
    void* mDisplay = nullptr;
    std::string mPlatform;
    std::string mExtensions;
    bool mHardware = false;
};

/// One GL 4.5 core context and its entry points. Used by one thread at a time.
class GlContext {
  public:
    /// Creates a context on `display` and makes it current on the calling thread. Errors:
    /// kUnsupported (no GL 4.5 core context here), kInternal.
    static Result<std::unique_ptr<GlContext>> create(std::shared_ptr<EglDisplay> display,
                                                     bool debug);
    ~GlContext();
    GlContext(const GlContext&) = delete;
    GlContext& operator=(const GlContext&) = delete;

    /// Makes this context current on the calling thread (a no-op when it already is).
    Status makeCurrent();
    /// Releases it from the calling thread, so that another thread can make it current.
    void release();
    /// Ok while the context works; kInternal "GPU context lost …" after a reset
    /// (glGetGraphicsResetStatus) or after simulateLoss().
    Status health();
    /// A test hook: the next health() reports the context lost, as after a GPU reset.
    void simulateLoss() { mSimulatedLoss = true; }

    const GlApi& gl() const { return mGl; }
    const DeviceInfo& info() const { return mInfo; }

  private:
    GlContext() = default;
    void readInfo();

    std::shared_ptr<EglDisplay> mDisplay;
    void* mContext = nullptr;
    GlApi mGl;
    DeviceInfo mInfo;
    bool mRobust = false;
    bool mSimulatedLoss = false;
};

} // namespace tessera::gpu
