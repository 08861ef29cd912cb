#pragma once
/// \file
/// LogEvent: one structured log line (message plus key/value fields) written through spdlog's
/// default logger, which configureLogging() set to JSON or text.

#include <cstdint>
#include <spdlog/spdlog.h>
#include <string>
#include <string_view>

namespace tessera::server {

/// Builds one event and writes it when emitted. Cheap when the level is off.
/// Usage: `LogEvent(spdlog::level::info, "session opened").field("session", id).emit();`
class LogEvent {
  public:
    LogEvent(spdlog::level::level_enum level, std::string_view message);
    LogEvent& field(std::string_view key, std::string_view value);
    LogEvent& field(std::string_view key, const char* value) {
        return field(key, std::string_view(value));
    }
    LogEvent& field(std::string_view key, const std::string& value) {
        return field(key, std::string_view(value));
    }
    LogEvent& field(std::string_view key, uint64_t value);
    LogEvent& field(std::string_view key, uint32_t value) { return field(key, uint64_t(value)); }
    LogEvent& field(std::string_view key, int value) { return field(key, int64_t(value)); }
    LogEvent& field(std::string_view key, int64_t value);
    LogEvent& field(std::string_view key, bool value);
    void emit();

  private:
    void raw(std::string_view key, std::string_view rendered, bool quoted);

    spdlog::level::level_enum mLevel;
    bool mEnabled;
    std::string mText; ///< json: `"msg":"...","k":v`; text: `msg k=v`
};

/// Whether the logs are JSON (set by configureLogging()).
bool logIsJson();

/// `text` escaped for a JSON string body (quotes, backslash, control characters).
std::string jsonEscape(std::string_view text);

} // namespace tessera::server
