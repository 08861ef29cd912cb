#include "daemon_log.h"

#include "tessera/server/daemon.h"

#include <atomic>
#include <cstdio>
#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/stdout_sinks.h>

namespace tessera::server {
namespace {

std::atomic<bool> gJson{false};

} // namespace

bool logIsJson() { return gJson.load(std::memory_order_relaxed); }

std::string jsonEscape(std::string_view text) {
    std::string out;
    out.reserve(text.size() + 2);
    for (const char c : text) {
        switch (c) {
        case '"': out += "\\\""; break;
        case '\\': out += "\\\\"; break;
        case '\n': out += "\\n"; break;
        case '\r': out += "\\r"; break;
        case '\t': out += "\\t"; break;
        default:
            if (static_cast<unsigned char>(c) < 0x20) {
                char buffer[8];
                std::snprintf(buffer, sizeof buffer, "\\u%04x", unsigned(c));
                out += buffer;
            } else {
                out += c;
            }
        }
    }
    return out;
}

LogEvent::LogEvent(spdlog::level::level_enum level, std::string_view message)
    : mLevel(level), mEnabled(spdlog::should_log(level)) {
    if (!mEnabled) return;
    if (logIsJson()) {
        mText = "\"msg\":\"";
        mText += jsonEscape(message);
        mText += '"';
    } else {
        mText = std::string(message);
    }
}

void LogEvent::raw(std::string_view key, std::string_view rendered, bool quoted) {
    if (!mEnabled) return;
    if (logIsJson()) {
        mText += ",\"";
        mText += jsonEscape(key);
        mText += "\":";
        if (quoted) mText += '"';
        mText += quoted ? jsonEscape(rendered) : std::string(rendered);
        if (quoted) mText += '"';
    } else {
        mText += ' ';
        mText += key;
        mText += '=';
        mText += rendered;
    }
}

LogEvent& LogEvent::field(std::string_view key, std::string_view value) {
    raw(key, value, true);
    return *this;
}
LogEvent& LogEvent::field(std::string_view key, uint64_t value) {
    raw(key, std::to_string(value), false);
    return *this;
}
LogEvent& LogEvent::field(std::string_view key, int64_t value) {
    raw(key, std::to_string(value), false);
    return *this;
}
LogEvent& LogEvent::field(std::string_view key, bool value) {
    raw(key, value ? "true" : "false", false);
    return *this;
}

void LogEvent::emit() {
    if (mEnabled) spdlog::log(mLevel, "{}", mText);
}

Status configureLogging(const std::string& level, const std::string& format) {
    const spdlog::level::level_enum parsed = spdlog::level::from_str(level);
    if (parsed == spdlog::level::off && level != "off") {
        return {ErrorCode::kInvalidArgument, "log level: unknown value '" + level + "'"};
    }
    if (format != "json" && format != "text") {
        std::string message = "log format: expected json or text, got '";
        message += format;
        message += '\'';
        return {ErrorCode::kInvalidArgument, std::move(message)};
    }
    auto logger = std::make_shared<spdlog::logger>(
        "tesserad", std::make_shared<spdlog::sinks::stderr_sink_mt>());
    gJson = format == "json";
    // One JSON object per line: the event text already holds "msg" and the fields.
    const std::string pattern =
        gJson ? R"({"ts":"%Y-%m-%dT%H:%M:%S.%fZ","level":"%l",%v})" : "%Y-%m-%dT%H:%M:%S.%eZ %l %v";
    logger->set_formatter(
        std::make_unique<spdlog::pattern_formatter>(pattern, spdlog::pattern_time_type::utc));
    logger->set_level(parsed);
    logger->flush_on(spdlog::level::warn);
    spdlog::set_default_logger(std::move(logger));
    return Status::ok();
}

} // namespace tessera::server
