// importDocument / importDocumentFromMemory: one MuPDF context per call, all MuPDF work in
// runImport (a function whose frame holds only plain values, so longjmp skips no destructor),
// the translation in a PageTranslator created before and finished after it.
#include "tessera/import/importer.h"

#include "document_sniffer.h"
#include "import_device.h"
#include "mupdf.h"
#include "page_translator.h"
#include "svg/svg_import.h"
#include "svg_repair.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string_view>
#include <sys/stat.h>
#include <vector>

namespace tessera::import {
namespace {

/// What runImport reads and writes. Trivially destructible on purpose.
struct ImportJob {
    const char* path = nullptr; ///< file to open, or null for `bytes`
    const uint8_t* bytes = nullptr;
    size_t size = 0;
    const char* magic = nullptr;   ///< handler name; null = the path's own name
    const char* sniffed = nullptr; ///< handler from the content, used when `magic` names none
    uint32_t page = 0;
    PageTranslator* translator = nullptr;
    int pageCount = 0;
    ErrorCode code = ErrorCode::kOk;
    char message[512] = {};
};

enum Stage : int { kStageOpen, kStageCount, kStageLoad, kStageRun };

void setError(ImportJob* job, ErrorCode code, const char* message) {
    job->code = code;
    std::snprintf(job->message, sizeof(job->message), "%s", message ? message : "");
}

ErrorCode codeForMupdfError(int mupdfError, int stage) {
    if (mupdfError == FZ_ERROR_MEMORY) return ErrorCode::kOutOfMemory;
    if (mupdfError == FZ_ERROR_ABORT && stage == kStageRun) return ErrorCode::kCancelled;
    return ErrorCode::kParse;
}

void ignoreMessage(void*, const char*) {} // MuPDF would print warnings and errors to stderr

/// Opens the document; raises MuPDF errors (call inside fz_try). Plain values only.
fz_document* openDocument(fz_context* ctx, const ImportJob* job, fz_stream** stream) {
    const char* magic = job->magic ? job->magic : job->path;
    if (!magic || !fz_recognize_document(ctx, magic)) magic = job->sniffed;
    if (!magic) fz_throw(ctx, FZ_ERROR_GENERIC, "unrecognized document type");
    if (job->path && magic == job->path) return fz_open_document(ctx, job->path);
    *stream = job->path ? fz_open_file(ctx, job->path) : fz_open_memory(ctx, job->bytes, job->size);
    return fz_open_document_with_stream(ctx, magic, *stream);
}

/// Loads page job->page and runs it through the import device; raises MuPDF errors.
void runPage(fz_context* ctx, ImportJob* job, fz_document* doc, fz_page** page, fz_device** dev,
             fz_cookie* cookie, volatile int* stage) {
    *stage = kStageLoad;
    *page = fz_load_page(ctx, doc, static_cast<int>(job->page));
    const fz_rect bounds = fz_bound_page(ctx, *page);
    *dev = newImportDevice(ctx, job->translator);
    job->translator->begin(ctx, *dev, cookie, bounds);
    const IccSpaceSink sink = job->translator->iccSpaceSink();
    // Before the run loads any color space or image.
    installPageResourcesNoThrow(ctx, *page, sink, job->translator->maxJpxPixels());
    findOutputIntentNoThrow(ctx, *page, sink);
    *stage = kStageRun;
    fz_run_page(ctx, *page, *dev, fz_identity, cookie);
    fz_close_device(ctx, *dev);
}

void runImport(ImportJob* job) {
    fz_context* ctx = fz_new_context(nullptr, nullptr, FZ_STORE_DEFAULT);
    if (!ctx) {
        setError(job, ErrorCode::kOutOfMemory, "cannot create a MuPDF context");
        return;
    }
    fz_set_warning_callback(ctx, ignoreMessage, nullptr);
    fz_set_error_callback(ctx, ignoreMessage, nullptr);
    fz_document* doc = nullptr;
    fz_page* page = nullptr;
    fz_stream* stream = nullptr;
    fz_device* dev = nullptr;
    fz_cookie cookie;
    std::memset(&cookie, 0, sizeof(cookie));
    volatile int stage = kStageOpen;
    fz_var(doc);
    fz_var(page);
    fz_var(stream);
    fz_var(dev);
    fz_try(ctx) {
        fz_register_document_handlers(ctx);
        doc = openDocument(ctx, job, &stream);
        stage = kStageCount;
        job->pageCount = fz_count_pages(ctx, doc);
        if (job->pageCount <= 0)
            setError(job, ErrorCode::kParse, "the document has no pages");
        else if (job->page >= static_cast<uint32_t>(job->pageCount))
            setError(job, ErrorCode::kNotFound, "page out of range");
        else
            runPage(ctx, job, doc, &page, &dev, &cookie, &stage);
    }
    fz_always(ctx) {
        job->translator->releaseMupdf();
        fz_drop_device(ctx, dev);
        fz_drop_page(ctx, page);
        fz_drop_document(ctx, doc);
        fz_drop_stream(ctx, stream);
    }
    fz_catch(ctx) {
        setError(job, codeForMupdfError(fz_caught(ctx), stage), fz_caught_message(ctx));
    }
    fz_drop_context(ctx);
}

/// Runs the job and turns its outcome into a Result. The translator outlives runImport.
/// `svg`: the document is SVG (PageTranslator's svgSource).
Result<ImportResult> runJob(ImportJob& job, const ImportOptions& options, bool svg = false) {
    PageTranslator translator(options.limits, svg);
    job.translator = &translator;
    job.page = options.page;
    runImport(&job);
    if (translator.failed()) return translator.failure();
    if (job.code == ErrorCode::kNotFound)
        return Status(job.code, "page " + std::to_string(options.page) +
                                    " out of range: the document has " +
                                    std::to_string(job.pageCount) + " pages");
    if (job.code != ErrorCode::kOk) return Status(job.code, std::string("MuPDF: ") + job.message);
    return translator.finish(static_cast<uint32_t>(job.pageCount));
}

/// Whether MuPDF will read the input as SVG: its name (or magic) says so, or it names nothing
/// and the content does.
bool isSvgInput(std::string name, const char* sniffed) {
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    const bool named = name.ends_with("svg") || name.ends_with("svgz") || name.ends_with("svg+xml");
    const size_t dot = name.find_last_of("./");
    const bool namesOther = dot != std::string::npos && name[dot] == '.' && !named;
    return named || (!namesOther && sniffed && std::string_view(sniffed) == "svg");
}

/// Runs an SVG from memory, repaired first where MuPDF would hang on it (svg_repair.h).
Result<ImportResult> runSvgJob(ImportJob& job, std::span<const uint8_t> bytes,
                               const ImportOptions& options) {
    const std::optional<std::vector<uint8_t>> repaired = repairSvgPoints(bytes);
    if (repaired) bytes = *repaired;
    job.path = nullptr;
    job.bytes = bytes.data();
    job.size = bytes.size();
    job.magic = "svg";
    return runJob(job, options, true);
}

/// Reads a whole file of about `expectedSize` bytes (from stat) with one read when the size
/// holds; kIo with the reason on failure.
Result<std::vector<uint8_t>> readWholeFile(const std::string& path, size_t expectedSize) {
    std::FILE* file = std::fopen(path.c_str(), "rb");
    if (!file) return Status(ErrorCode::kIo, "cannot open " + path + ": " + std::strerror(errno));
    std::vector<uint8_t> bytes(expectedSize + 1);
    size_t size = 0, n;
    while ((n = std::fread(bytes.data() + size, 1, bytes.size() - size, file)) > 0) {
        size += n;
        if (size == bytes.size()) bytes.resize(bytes.size() * 2); // the file grew meanwhile
    }
    const bool readError = std::ferror(file) != 0;
    std::fclose(file);
    if (readError) return Status(ErrorCode::kIo, "cannot read " + path);
    bytes.resize(size);
    return bytes;
}

} // namespace

Result<ImportResult> importDocument(const std::string& path, const ImportOptions& options) {
    struct stat info {};
    if (::stat(path.c_str(), &info) != 0)
        return Status(ErrorCode::kIo, "cannot open " + path + ": " + std::strerror(errno));
    if (!S_ISREG(info.st_mode)) return Status(ErrorCode::kIo, "not a regular file: " + path);
    std::FILE* file = std::fopen(path.c_str(), "rb");
    if (!file) return Status(ErrorCode::kIo, "cannot open " + path + ": " + std::strerror(errno));
    std::vector<uint8_t> head(kSniffBytes);
    head.resize(std::fread(head.data(), 1, head.size(), file));
    const bool readError = std::ferror(file) != 0;
    std::fclose(file);
    if (readError) return Status(ErrorCode::kIo, "cannot read " + path);
    ImportJob job;
    job.path = path.c_str();
    job.sniffed = sniffDocumentType(head);
    if (isSvgInput(path, job.sniffed)) {
        if (static_cast<uint64_t>(info.st_size) > options.svg.maxFileBytes)
            return Status(
                ErrorCode::kLimitExceeded,
                "SVG file size " + std::to_string(info.st_size) +
                    " over the limit maxFileBytes = " + std::to_string(options.svg.maxFileBytes));
        auto bytes = readWholeFile(path, static_cast<size_t>(info.st_size));
        if (!bytes) return bytes.status();
        if (!options.svgThroughMupdf) {
            const size_t slash = path.find_last_of('/');
            const std::string directory = slash == std::string::npos ? "." : path.substr(0, slash);
            return svg::importSvg(bytes.value(), directory.empty() ? "/" : directory, options);
        }
        return runSvgJob(job, bytes.value(), options);
    }
    return runJob(job, options);
}

Result<ImportResult> importDocumentFromMemory(std::span<const uint8_t> bytes,
                                              const std::string& magic,
                                              const ImportOptions& options) {
    ImportJob job;
    job.bytes = bytes.data();
    job.size = bytes.size();
    job.magic = magic.c_str();
    job.sniffed = sniffDocumentType(bytes);
    if (isSvgInput(magic, job.sniffed)) {
        if (!options.svgThroughMupdf) return svg::importSvg(bytes, {}, options);
        return runSvgJob(job, bytes, options);
    }
    return runJob(job, options);
}

} // namespace tessera::import
