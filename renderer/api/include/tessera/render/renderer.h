#pragma once
/// \file
/// The renderer seam: the one interface the CLI, the daemon and the tests render through.
/// Backends (null, CPU, later GPU) implement `Renderer`; nothing above this seam sees a
/// rasterizer or GL.

#include "tessera/dl/display_list.h"
#include "tessera/render/render_target.h"

#include <atomic>
#include <bitset>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace tessera::render {

enum class BackendKind : uint8_t { kAuto = 0, kCpu = 1, kGpu = 2, kNull = 3 };

const char* backendKindName(BackendKind kind);
/// Parses "auto", "cpu", "gpu", "null".
Result<BackendKind> parseBackendKind(std::string_view text);

/// A rectangle of output pixels: [x, x + width) × [y, y + height).
struct PixelRect {
    int32_t x = 0, y = 0;
    uint32_t width = 0, height = 0;
    bool isEmpty() const { return width == 0 || height == 0; }
};

class PreparedList;

/// How to render one display list.
struct RenderOptions {
    /// Size of the whole output image, pixels.
    uint32_t width = 0, height = 0;
    /// Page space → output pixel space (y down, origin at the output's top-left).
    dl::Affine pageToDevice = {};
    /// The part of the output to render; empty = all of it. The target's size must equal the
    /// region's size; target pixel (0, 0) is output pixel (region.x, region.y).
    PixelRect region = {};
    /// Worker threads; 0 = one per hardware thread.
    uint32_t threads = 0;
    /// Side of the square tiles work is split into, pixels (16..4096).
    uint32_t tileSize = 256;
    bool antialias = true;
    /// Maximum distance between a curve and its polyline, device pixels (0.01..4).
    float flatteningTolerance = 0.1f;
    /// When set and becoming true, rendering stops at the next tile and returns kCancelled.
    const std::atomic<bool>* cancel = nullptr;
    /// What Renderer::prepare() of the same backend built for this list with this transform and
    /// tolerance, or null. render() then reuses it instead of preparing the list again; a
    /// prepared list of another backend, list, transform or tolerance is kInvalidArgument.
    const PreparedList* prepared = nullptr;
    /// NChannel targets: the CMYK output ICC profile; null = the list's CMYK output intent, else
    /// the default CMYK profile (render_common's ColorConverter).
    std::shared_ptr<const std::vector<uint8_t>> outputProfile;
    /// RGB targets: the display color space of the output, a name of the OpenColorIO config
    /// (render_common's displaySpaceNames(): "sRGB", "Linear sRGB", "Display P3", "Rec.709");
    /// empty = sRGB, the rendering space. Converted on the final pixels (paper §5).
    std::string displaySpace;
};

/// Whether two RenderOptions::outputProfile values name the same profile: both none, or the
/// same bytes (each daemon job plans its own copy of one profile).
inline bool sameOutputProfile(const std::shared_ptr<const std::vector<uint8_t>>& a,
                              const std::shared_ptr<const std::vector<uint8_t>>& b) {
    return a == b || (a != nullptr && b != nullptr && *a == *b);
}

/// What a target's pixels are, without the memory: its format and spot channels.
struct PixelLayout {
    PixelFormat format = PixelFormat::kRgba8Premultiplied;
    std::vector<std::string> spots; ///< NChannel only
    static PixelLayout of(const RenderTarget& t) { return {t.format, t.spots}; }
    bool operator==(const PixelLayout&) const = default;
};

/// What a backend derives from one display list for one page → device transform, one
/// flattening tolerance and one output (pixel layout and profile) before it draws any part of it
/// (device-space geometry, resolved colors). It does not depend on the region, so a job split into
/// tiles prepares once and every tile — on any thread, through any instance of the same backend —
/// renders from it. Immutable once built; keeps the list's data alive.
class PreparedList {
  public:
    virtual ~PreparedList() = default;
    virtual BackendKind kind() const = 0;
    /// The memory it holds beyond the list's own, bytes (an estimate within a small factor):
    /// what a cache of preparations budgets with.
    virtual uint64_t bytes() const = 0;
};

/// What a backend can do.
struct Capabilities {
    std::bitset<dl::kCommandTagCount> commands; ///< tags drawn (others give kUnsupported)
    bool rgba8 = true;                          ///< PixelFormat::kRgba8Premultiplied
    bool nchannel = false;                      ///< PixelFormat::kNChannel8
    bool hardware = false;                      ///< runs on a real GPU
    uint32_t maxSamples = 0;                    ///< MSAA samples (0 = analytic coverage)
    uint32_t maxTargetDimension = 1u << 15;     ///< width or height of one target
    /// GPU backends: the device ("llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 (Core Profile)
    /// Mesa 22.3.6"), its extension count and the limits the backend plans with; empty and 0
    /// otherwise. Backend::report() has them too, for /metrics.
    std::string device;
    uint32_t extensions = 0;
    uint32_t maxTextureSize = 0, maxColorAttachments = 0, maxDrawBuffers = 0;
};

/// What a backend tells about itself for the log and /metrics: facts (its device and driver) and
/// figures (pool sizes, hit counts).
struct BackendReport {
    std::vector<std::pair<std::string, std::string>> info; ///< e.g. {"renderer", "llvmpipe …"}
    struct Figure {
        std::string name; ///< Prometheus name without the "tessera_" prefix
        std::string help;
        double value = 0;
        bool counter = false; ///< else a gauge
    };
    std::vector<Figure> figures;
};

/// A rendering backend. An instance may keep warm state (threads, contexts) between calls.
/// Thread-safety: render() may be called from one thread at a time per instance.
class Renderer {
  public:
    virtual ~Renderer() = default;

    /// Short stable name: "cpu", "gpu", "null".
    virtual const char* name() const = 0;
    virtual BackendKind kind() const = 0;
    virtual Capabilities capabilities() const = 0;

    /// Ok when render() would draw every construct of `list` with `options`; otherwise
    /// kUnsupported naming the first construct that is not drawn, or kInvalidArgument for bad
    /// options. Cheap: it does not render.
    virtual Status supports(const dl::DisplayList& list, const RenderOptions& options) const = 0;

    /// Renders `list` into `target`. Clears the target to transparent first. On error the
    /// target's contents are unspecified. Errors: kInvalidArgument (options/target mismatch),
    /// kUnsupported (a construct this backend does not draw yet), kCancelled, kOutOfMemory.
    virtual Status render(const dl::DisplayList& list, const RenderTarget& target,
                          const RenderOptions& options) = 0;

    /// The backend's facts and figures. Thread-safe: may be called from any thread while
    /// render() runs on another (it reports what the last render left).
    virtual BackendReport report() const { return {}; }

    /// Prepares `list` for every later render() with the same transform, tolerance, output
    /// profile and target layout (pass the result in RenderOptions::prepared). Null when the
    /// backend has nothing worth sharing. Uses options.pageToDevice, flatteningTolerance,
    /// outputProfile, displaySpace and threads only. Errors as render().
    virtual Result<std::shared_ptr<const PreparedList>>
    prepare(const dl::DisplayList& list, const RenderOptions& options, const PixelLayout& layout) {
        (void)list;
        (void)options;
        (void)layout;
        return std::shared_ptr<const PreparedList>();
    }
};

/// The part of validateOptions() that prepare() needs: tolerance in range, transform finite and
/// invertible.
Status validateGeometryOptions(const RenderOptions& options);

/// Checks options and target against each other and the list's limits: sizes non-zero and under
/// `maxOutputPixels`, region inside the output, target size = region size, tile size and
/// tolerance in range, transform finite and invertible.
Status validateOptions(const RenderOptions& options, const RenderTarget& target,
                       uint64_t maxOutputPixels = dl::Limits{}.maxOutputPixels);

/// The page → device transform that fits `page` into width × height keeping its aspect ratio,
/// centred (SVG's xMidYMid meet).
dl::Affine fitPageTransform(const dl::Rect& page, uint32_t width, uint32_t height);

/// The output side that keeps `page`'s aspect ratio when only the other side is given:
/// `given` × otherPageSide / givenPageSide, rounded, at least 1 (and at most UINT32_MAX).
/// Shared by `tessera render --width|--height` and the daemon's POST /v1/render, so that both
/// size a page the same way. Precondition: givenPageSide > 0.
uint32_t sideKeepingAspect(uint32_t given, float givenPageSide, float otherPageSide);

/// Output size and transform for rendering `page` at `dpi` (page units are 1/72 inch), sized as
/// `mutool draw -r` does: the transformed page box rounded out to whole pixels.
struct PageRaster {
    uint32_t width = 0, height = 0;
    dl::Affine pageToDevice;
};
Result<PageRaster> rasterAtDpi(const dl::Rect& page, float dpi);

/// A backend that draws nothing and always succeeds (clears the target). For server tests.
std::unique_ptr<Renderer> createNullRenderer();

} // namespace tessera::render
