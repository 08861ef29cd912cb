// The query, body and parameter rules of POST /v1/render.

#include "http_responses.h"
#include "render_request.h"
#include "tessera/dl/json.h"
#include "test_renderers.h"

#include <gtest/gtest.h>

namespace tessera::server {
namespace {

TEST(RenderRequestTest, ParsesTheQuery) {
    auto q = parseRenderQuery("width=640&height=480&backend=cpu&page=2");
    ASSERT_TRUE(q.isOk()) << q.status().toString();
    EXPECT_EQ(q->width, 640u);
    EXPECT_EQ(q->height, 480u);
    EXPECT_EQ(q->page, 2u);
    EXPECT_EQ(q->backend, render::BackendKind::kCpu);
    auto d = parseRenderQuery("dpi=%31%35%30");
    ASSERT_TRUE(d.isOk());
    EXPECT_FLOAT_EQ(*d->dpi, 150.0f);
    EXPECT_TRUE(parseRenderQuery("").isOk());
}

TEST(RenderRequestTest, RefusesBadQueries) {
    for (const char* bad :
         {"width=0", "width=-3", "width=abc", "dpi=0", "dpi=nan", "page=0", "backend=null",
          "zoom=2", "width=10&width=20", "dpi=72&width=10", "width=%4", "height=99999999999"}) {
        auto q = parseRenderQuery(bad);
        EXPECT_FALSE(q.isOk()) << bad;
        if (!q.isOk()) {
            EXPECT_EQ(q.status().code(), ErrorCode::kInvalidArgument) << bad;
        }
    }
}

TEST(RenderRequestTest, OneSideFollowsThePageAspectLikeTheCli) {
    const dl::DisplayList list = testing::sampleList(100, 80);
    RenderQuery query;
    query.width = 50;
    auto params = renderJobParams(query, list, 0);
    ASSERT_TRUE(params.isOk());
    EXPECT_EQ(params->width, 50u);
    EXPECT_EQ(params->height, 40u);
    EXPECT_EQ(params->priority, wire::PriorityClass::kInteractive);
    auto dpi = renderJobParams(RenderQuery{}, list, 1000);
    ASSERT_TRUE(dpi.isOk());
    EXPECT_EQ(dpi->width, 0u);
    EXPECT_FLOAT_EQ(dpi->dpi, 72.0f);
    EXPECT_EQ(dpi->deadlineMs, 1000u);
}

TEST(RenderRequestTest, DecodesByContentTypeOrSniffs) {
    const std::string json = dl::writeJson(testing::sampleList());
    EXPECT_TRUE(decodeRenderBody("application/json; charset=utf-8", json, 1).isOk());
    EXPECT_TRUE(decodeRenderBody("", "  " + json, 1).isOk());
    auto page2 = decodeRenderBody("application/json", json, 2);
    ASSERT_FALSE(page2.isOk());
    EXPECT_EQ(page2.status().code(), ErrorCode::kNotFound);
    auto garbage = decodeRenderBody("application/json", "{not json", 1);
    ASSERT_FALSE(garbage.isOk());
    EXPECT_EQ(garbage.status().code(), ErrorCode::kParse);
    EXPECT_FALSE(decodeRenderBody("application/x-tessera-display-list", "xyz", 1).isOk());
    EXPECT_FALSE(decodeRenderBody("application/pdf", "", 1).isOk());
}

TEST(RenderRequestTest, ABodyDecodedBeforeComesFromTheCache) {
    const std::string json = dl::writeJson(testing::sampleList());
    wire::DisplayListCache cache({});
    bool kept = true;
    auto first = decodeRenderBody("application/json", json, 1, &cache, &kept);
    ASSERT_TRUE(first.isOk()) << first.status().toString();
    EXPECT_TRUE(kept);
    auto again = decodeRenderBody("application/json; charset=utf-8", json, 1, &cache, &kept);
    ASSERT_TRUE(again.isOk());
    EXPECT_TRUE(kept);
    EXPECT_EQ(&again->data(), &first->data()); // the same decoded object
    EXPECT_EQ(cache.stats().hits, 1u);
    // Another media type decodes the same bytes its own way: not the same key.
    auto sniffed = decodeRenderBody("", json, 1, &cache, &kept);
    ASSERT_TRUE(sniffed.isOk());
    EXPECT_NE(&sniffed->data(), &first->data());
    EXPECT_EQ(cache.stats().entries, 2u);
    // Errors are not kept, and say nothing is kept.
    EXPECT_FALSE(decodeRenderBody("application/json", json, 2, &cache, &kept).isOk());
    EXPECT_FALSE(kept);
    EXPECT_EQ(cache.stats().entries, 2u);
    // Without a cache nothing is kept.
    ASSERT_TRUE(decodeRenderBody("application/json", json, 1, nullptr, &kept).isOk());
    EXPECT_FALSE(kept);
}

TEST(HttpResponsesTest, MapsErrorCodesAndEscapesJson) {
    namespace http = boost::beast::http;
    EXPECT_EQ(httpStatusOf(ErrorCode::kParse), http::status::bad_request);
    EXPECT_EQ(httpStatusOf(ErrorCode::kUnbalanced), http::status::bad_request);
    EXPECT_EQ(httpStatusOf(ErrorCode::kUnsupported), http::status::unprocessable_entity);
    EXPECT_EQ(httpStatusOf(ErrorCode::kUnavailable), http::status::service_unavailable);
    EXPECT_EQ(httpStatusOf(ErrorCode::kDeadlineExceeded), http::status::gateway_timeout);
    EXPECT_EQ(httpStatusOf(ErrorCode::kInternal), http::status::internal_server_error);
    EXPECT_EQ(errorJson({ErrorCode::kParse, "a \"b\"\\\n"}),
              "{\"code\":\"Parse\",\"message\":\"a \\\"b\\\"\\\\\\u000a\"}");
    const HttpResponse busy = errorResponse({ErrorCode::kBusy, "full"}, 11, 1001);
    EXPECT_EQ(busy[http::field::retry_after], "2");
}

} // namespace
} // namespace tessera::server
