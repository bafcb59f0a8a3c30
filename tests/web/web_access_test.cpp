// The live view's access rules: the token (query, cookie, bearer), the origin, the refusals.
#include <gtest/gtest.h>

#include <set>

#include "web/web_access.h"

namespace lauv::bridge {
namespace {

constexpr const char* kToken = "00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff";

WebAccess check(std::string_view target, std::string_view origin = "", std::string_view cookie = "",
                std::string_view authorization = "") {
  return check_web_access({target, "127.0.0.1:8123", origin, cookie, authorization}, kToken, 8123);
}

TEST(WebToken, IsSixtyFourHexDigitsAndNewEachTime) {
  std::set<std::string> seen;
  for (int i = 0; i < 20; ++i) {
    const std::string token = random_web_token();
    ASSERT_EQ(token.size(), 64u);
    EXPECT_EQ(token.find_first_not_of("0123456789abcdef"), std::string::npos) << token;
    seen.insert(token);
  }
  EXPECT_EQ(seen.size(), 20u);
}

TEST(WebToken, ComparesWholeTokens) {
  EXPECT_TRUE(same_token(kToken, kToken));
  EXPECT_FALSE(same_token(kToken, std::string(kToken).substr(0, 63)));
  std::string flipped = kToken;
  flipped.back() = '0';
  EXPECT_FALSE(same_token(kToken, flipped));
  EXPECT_FALSE(same_token("", kToken));
}

TEST(WebAccess, ReadsQueryAndCookieValues) {
  EXPECT_EQ(query_value("a=1&token=xyz&b=2", "token").value(), "xyz");
  EXPECT_FALSE(query_value("tokens=1", "token"));
  EXPECT_EQ(cookie_value("x=1; lauv_hil_token_8123=abc ;y=2", "lauv_hil_token_8123").value(), "abc");
  EXPECT_FALSE(cookie_value("lauv_hil_token_8124=abc", "lauv_hil_token_8123"));
  EXPECT_EQ(web_token_cookie_name(8123), "lauv_hil_token_8123");
}

TEST(WebAccess, NoTokenIsUnauthorised) {
  const WebAccess a = check("/");
  EXPECT_EQ(a.status, 401);
  EXPECT_NE(a.reason.find("token"), std::string::npos);
  EXPECT_EQ(check("/ws").status, 401);
  EXPECT_EQ(check("/api/snapshot?x=1").status, 401);
  // Another run's cookie on the same host is not this run's.
  EXPECT_EQ(check("/", "", std::string("lauv_hil_token_9999=") + kToken).status, 401);
}

TEST(WebAccess, WrongTokenIsForbidden) {
  EXPECT_EQ(check("/?token=123").status, 403);
  EXPECT_EQ(check("/app.js", "", "lauv_hil_token_8123=nope").status, 403);
  EXPECT_EQ(check("/api/snapshot", "", "", "Bearer nope").status, 403);
}

TEST(WebAccess, TheTokenOpensEveryPath) {
  const WebAccess query = check(std::string("/?token=") + kToken);
  EXPECT_EQ(query.status, 200);
  EXPECT_TRUE(query.token_in_query);  // the reply sets the cookie
  EXPECT_EQ(query.path, "/");
  const WebAccess cookie = check("/app.js", "", std::string("other=1; lauv_hil_token_8123=") + kToken);
  EXPECT_EQ(cookie.status, 200);
  EXPECT_FALSE(cookie.token_in_query);
  EXPECT_EQ(cookie.path, "/app.js");
  EXPECT_EQ(check("/api/snapshot", "", "", std::string("Bearer ") + kToken).status, 200);
}

TEST(WebAccess, AForeignOriginIsForbiddenEvenWithTheToken) {
  const std::string cookie = std::string("lauv_hil_token_8123=") + kToken;
  EXPECT_EQ(check("/ws", "http://127.0.0.1:8123", cookie).status, 200);
  const WebAccess foreign = check("/ws", "http://evil.example", cookie);
  EXPECT_EQ(foreign.status, 403);
  EXPECT_NE(foreign.reason.find("origin"), std::string::npos);
  EXPECT_EQ(check("/ws", "http://127.0.0.1:8124", cookie).status, 403);  // another port is another origin
  EXPECT_EQ(check("/ws", "null", cookie).status, 403);
}

}  // namespace
}  // namespace lauv::bridge
