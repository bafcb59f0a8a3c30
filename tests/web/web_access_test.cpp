// The live view's access rules: the token (query, cookie, bearer), the origin, the refusals.
#include <gtest/gtest.h>

#include <set>

#include "web/web_access.h"

namespace lauv::bridge {
namespace {

constexpr const char* kToken = "00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff";

WebAccess check(std::string_view target, std::string_view origin = "", std::string_view authorization = "",
                std::string_view host = "127.0.0.1:8123") {
  return check_web_access({target, host, origin, authorization}, kToken, 8123);
}
const std::string kQuery = std::string("?token=") + kToken;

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

TEST(WebAccess, ReadsQueryValues) {
  EXPECT_EQ(query_value("a=1&token=xyz&b=2", "token").value(), "xyz");
  EXPECT_FALSE(query_value("tokens=1", "token"));
}

TEST(WebAccess, NoTokenIsUnauthorised) {
  const WebAccess a = check("/");
  EXPECT_EQ(a.status, 401);
  EXPECT_EQ(a.refusal, WebRefusal::kNoToken);
  EXPECT_NE(a.reason.find("token"), std::string::npos);
  EXPECT_EQ(check("/ws").status, 401);
  EXPECT_EQ(check("/api/snapshot?x=1").status, 401);
}

TEST(WebAccess, WrongTokenIsForbidden) {
  EXPECT_EQ(check("/?token=123").status, 403);
  EXPECT_EQ(check("/?token=123").refusal, WebRefusal::kWrongToken);
  EXPECT_EQ(check("/api/snapshot", "", "Bearer nope").status, 403);
}

TEST(WebAccess, TheTokenOpensEveryPath) {
  const WebAccess page = check("/" + kQuery);
  EXPECT_EQ(page.status, 200);
  EXPECT_EQ(page.path, "/");
  EXPECT_EQ(check("/app.js" + kQuery).path, "/app.js");
  EXPECT_EQ(check("/ws" + kQuery, "http://127.0.0.1:8123").status, 200);
  EXPECT_EQ(check("/api/snapshot", "", std::string("Bearer ") + kToken).status, 200);
  EXPECT_EQ(check("/" + kQuery, "", "", "localhost:8123").status, 200);
  EXPECT_EQ(check("/" + kQuery, "", "", "[::1]:8123").status, 200);
}

TEST(WebAccess, AForeignOriginIsForbiddenEvenWithTheToken) {
  const WebAccess foreign = check("/ws" + kQuery, "http://evil.example");
  EXPECT_EQ(foreign.status, 403);
  EXPECT_EQ(foreign.refusal, WebRefusal::kOrigin);
  EXPECT_EQ(check("/ws" + kQuery, "http://127.0.0.1:8124").status, 403);  // another port is another origin
  EXPECT_EQ(check("/ws" + kQuery, "null").status, 403);
}

TEST(WebAccess, AnotherHostNameIsForbiddenUnlessRemoteIsAllowed) {
  // A page whose own name was made to resolve to 127.0.0.1 (DNS rebinding) sends that name.
  const WebAccess rebound = check("/" + kQuery, "", "", "evil.example:8123");
  EXPECT_EQ(rebound.status, 403);
  EXPECT_EQ(rebound.refusal, WebRefusal::kHost);
  EXPECT_EQ(check("/" + kQuery, "", "", "127.0.0.1:9999").status, 403);
  EXPECT_EQ(check_web_access({"/" + kQuery, "hil-bench.lan:8123", "", ""}, kToken, 8123, true).status, 200);
}

}  // namespace
}  // namespace lauv::bridge
