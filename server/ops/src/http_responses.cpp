#include "http_responses.h"

#include <boost/beast/http/field.hpp>
#include <cstdio>

namespace tessera::server {

namespace http = boost::beast::http;

http::status httpStatusOf(ErrorCode code) {
    switch (code) {
    case ErrorCode::kInvalidArgument:
    case ErrorCode::kParse:
    case ErrorCode::kLimitExceeded:
    case ErrorCode::kUnbalanced:
    case ErrorCode::kNotFound: return http::status::bad_request;
    case ErrorCode::kUnsupported: return http::status::unprocessable_entity;
    case ErrorCode::kBusy:
    case ErrorCode::kUnavailable: return http::status::service_unavailable;
    case ErrorCode::kDeadlineExceeded: return http::status::gateway_timeout;
    default: return http::status::internal_server_error;
    }
}

std::string errorJson(const Status& error) {
    std::string json =
        std::string("{\"code\":\"") + errorCodeName(error.code()) + "\",\"message\":\"";
    for (const char c : error.message()) {
        if (c == '"' || c == '\\') {
            json += '\\';
            json += c;
        } else if (static_cast<unsigned char>(c) < 0x20) {
            char escaped[8];
            std::snprintf(escaped, sizeof escaped, "\\u%04x", unsigned(c));
            json += escaped;
        } else {
            json += c;
        }
    }
    return json + "\"}";
}

HttpResponse makeResponse(http::status status, unsigned version, const std::string& contentType,
                          std::string body) {
    HttpResponse response(status, version);
    response.set(http::field::server, "tesserad");
    response.set(http::field::content_type, contentType);
    response.body() = std::move(body);
    response.prepare_payload();
    return response;
}

HttpResponse errorResponse(const Status& error, unsigned version, uint32_t retryAfterMs) {
    const http::status status = httpStatusOf(error.code());
    HttpResponse response = makeResponse(status, version, "application/json", errorJson(error));
    if (status == http::status::service_unavailable && retryAfterMs > 0)
        response.set(http::field::retry_after,
                     std::to_string((uint64_t(retryAfterMs) + 999) / 1000));
    return response;
}

HttpResponse pngResponse(const std::vector<uint8_t>& png, unsigned version) {
    return makeResponse(http::status::ok, version, "image/png",
                        std::string(png.begin(), png.end()));
}

} // namespace tessera::server
