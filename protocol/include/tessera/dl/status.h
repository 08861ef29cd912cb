#pragma once
/// \file
/// Status and Result<T>: the error channel of every Tessera module.
///
/// Expected failures (bad input, unsupported features, limits, I/O, out of memory) travel as a
/// `Status` with a stable `ErrorCode` and a human message. No exception crosses a module's public
/// API. Contract bugs use TESSERA_ASSERT / TESSERA_CHECK instead (see assert.h).

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace tessera {

/// Stable error codes. Values are part of the wire protocol: never renumber, only append.
enum class ErrorCode : uint16_t {
    kOk = 0,
    kInvalidArgument = 1,   ///< malformed input: bad index, bad value, wrong arity
    kLimitExceeded = 2,     ///< input is well-formed but over a named limit
    kUnbalanced = 3,        ///< push/pop or begin/end commands do not match
    kUnsupported = 4,       ///< a valid construct this backend or importer cannot do yet
    kParse = 5,             ///< text form (JSON, SVG, PDF) could not be parsed
    kIo = 6,                ///< file or socket error
    kOutOfMemory = 7,       ///< an allocation the input asked for failed
    kInternal = 8,          ///< a failure inside a library we call (MuPDF, OIIO, GL)
    kCancelled = 9,         ///< the caller asked to stop
    kNotFound = 10,         ///< a named resource, page or file does not exist
    kBusy = 11,             ///< the server's queue is full; retry after the hinted delay
    kDeadlineExceeded = 12, ///< the job's deadline passed before it finished
    kAlreadyExists = 13,    ///< a job with the same idempotency key is still queued or running
    kUnavailable = 14,      ///< the server is draining or not ready; retry elsewhere or later
    kUnauthenticated = 15,  ///< the hello carried no token or a wrong one
    kProtocol = 16,         ///< a frame broke the wire protocol (magic, version, size, order)
};
/// One past the largest ErrorCode value, for tables indexed by code.
inline constexpr uint16_t kErrorCodeCount = 17;

/// Short stable name of a code, e.g. "LimitExceeded". Never null.
const char* errorCodeName(ErrorCode code);

/// An error code plus a message. Cheap to copy when ok (the message is empty).
class [[nodiscard]] Status {
  public:
    Status() = default;
    Status(ErrorCode code, std::string message) : mCode(code), mMessage(std::move(message)) {}

    static Status ok() { return {}; }

    bool isOk() const { return mCode == ErrorCode::kOk; }
    explicit operator bool() const { return isOk(); }
    ErrorCode code() const { return mCode; }
    const std::string& message() const { return mMessage; }

    /// "CodeName: message", for logs and one-line CLI errors.
    std::string toString() const;

  private:
    ErrorCode mCode = ErrorCode::kOk;
    std::string mMessage;
};

/// Either a value or a non-ok Status. Like std::expected, which clang 14 lacks.
template <typename T> class [[nodiscard]] Result {
  public:
    Result(T value) : mStorage(std::in_place_index<0>, std::move(value)) {}
    Result(Status status) : mStorage(std::in_place_index<1>, std::move(status)) {}
    Result(ErrorCode code, std::string message)
        : mStorage(std::in_place_index<1>, Status(code, std::move(message))) {}

    bool isOk() const { return mStorage.index() == 0; }
    explicit operator bool() const { return isOk(); }

    /// Precondition: isOk().
    T& value() & { return std::get<0>(mStorage); }
    const T& value() const& { return std::get<0>(mStorage); }
    T&& value() && { return std::get<0>(std::move(mStorage)); }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }
    T& operator*() & { return value(); }
    const T& operator*() const& { return value(); }

    /// The error, or an ok Status when a value is held.
    Status status() const { return isOk() ? Status::ok() : std::get<1>(mStorage); }

  private:
    std::variant<T, Status> mStorage;
};

} // namespace tessera

/// Returns the Status from the enclosing function when `expr` is not ok.
#define TESSERA_RETURN_IF_ERROR(expr)                                                              \
    do {                                                                                           \
        ::tessera::Status tesseraStatus_ = (expr);                                                 \
        if (!tesseraStatus_.isOk()) return tesseraStatus_;                                         \
    } while (false)
