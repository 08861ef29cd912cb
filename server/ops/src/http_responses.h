#pragma once
/// \file
/// The HTTP answers of the ops port: plain text, PNG, and JSON errors mapped from ErrorCode.
/// Pure functions; thread-safe.

#include "tessera/dl/status.h"

#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace tessera::server {

using HttpRequest = boost::beast::http::request<boost::beast::http::string_body>;
using HttpResponse = boost::beast::http::response<boost::beast::http::string_body>;

/// The HTTP status of an error: kInvalidArgument, kParse, kLimitExceeded, kUnbalanced and
/// kNotFound (a page past the end) → 400; kUnsupported → 422; kBusy and kUnavailable → 503;
/// kDeadlineExceeded → 504; anything else → 500.
boost::beast::http::status httpStatusOf(ErrorCode code);

/// `{"code": "<errorCodeName>", "message": "..."}` with `message` JSON-escaped.
std::string errorJson(const Status& error);

/// A response with `status`, `contentType` and `body`, for a request of HTTP `version`.
HttpResponse makeResponse(boost::beast::http::status status, unsigned version,
                          const std::string& contentType, std::string body);

/// The JSON error response of `error` (not ok). A `retryAfterMs` > 0 on a 503 adds a
/// `Retry-After` header: the hint in whole seconds, rounded up.
HttpResponse errorResponse(const Status& error, unsigned version, uint32_t retryAfterMs = 0);

/// A 200 image/png response carrying `png`.
HttpResponse pngResponse(const std::vector<uint8_t>& png, unsigned version);

} // namespace tessera::server
