#include "annotate/request_gate.h"

#include <gtest/gtest.h>

#include "annotate/request_body.h"

namespace org::annotate {
namespace {

TEST(RequestGateTest, ParsesHostHeaders) {
  auto hp = ParseHostHeader("LocalHost:8765");
  ASSERT_TRUE(hp);
  EXPECT_EQ(hp->host, "localhost");
  EXPECT_EQ(hp->port, 8765);
  hp = ParseHostHeader("[::1]:9");
  ASSERT_TRUE(hp);
  EXPECT_EQ(hp->host, "[::1]");
  EXPECT_EQ(hp->port, 9);
  EXPECT_EQ(ParseHostHeader("127.0.0.1")->port, 80);
  for (const char* bad : {"", ":80", "a:b", "a:", "a:0", "a:65536", "a:-1", "[::1", "[]:1", "[::1]x", "a b:1",
                          "a/b:1", "a:1:2", "[zz]:1", "a:00000080"}) {
    EXPECT_FALSE(ParseHostHeader(bad)) << bad;
  }
}

TEST(RequestGateTest, OriginsAndCookies) {
  EXPECT_EQ(OriginOfUrl("http://127.0.0.1:5/x?y#z"), "http://127.0.0.1:5");
  EXPECT_EQ(OriginOfUrl("HTTP://Evil.example"), "http://evil.example");
  EXPECT_FALSE(OriginOfUrl("no scheme"));
  EXPECT_FALSE(OriginOfUrl("http:///path"));
  EXPECT_EQ(CookieValue("a=1; org_annotate_5=tok ;b=2", "org_annotate_5"), "tok");
  EXPECT_EQ(CookieValue("x=\"q\"", "x"), "q");
  EXPECT_FALSE(CookieValue("org_annotate_55=tok", "org_annotate_5"));
  EXPECT_FALSE(CookieValue("", "a"));
  EXPECT_TRUE(ConstantTimeEquals("abc", "abc"));
  EXPECT_FALSE(ConstantTimeEquals("abc", "abd"));
  EXPECT_FALSE(ConstantTimeEquals("abc", "ab"));
  const std::string t = NewSecretToken();
  EXPECT_EQ(t.size(), 32u);
  EXPECT_NE(t, NewSecretToken());
}

TEST(RequestGateTest, ChecksHostOriginAndSecret) {
  const RequestGate gate(AllowedHosts("0.0.0.0", {"robot.lan"}), 8765, "s3cret");
  GateRequest ok{"PUT", "127.0.0.1:8765", "http://localhost:8765", "", "org_annotate_8765=s3cret", ""};
  EXPECT_EQ(gate.Check(ok), "");
  GateRequest r = ok;
  r.host = "robot.lan:8765";
  EXPECT_EQ(gate.Check(r), "");
  r.host = "0.0.0.0:8765";  // the wildcard is not a name a page can have
  EXPECT_NE(gate.Check(r), "");
  r = ok;
  r.host = "evil.example:8765";
  EXPECT_NE(gate.Check(r).find("Host 'evil.example:8765' is refused"), std::string::npos);
  r = ok;
  r.origin = "http://evil.example";
  EXPECT_NE(gate.Check(r).find("Origin 'http://evil.example' is refused"), std::string::npos);
  r.origin = "https://127.0.0.1:8765";
  EXPECT_NE(gate.Check(r), "");
  r.origin = "";
  r.referer = "http://evil.example:8765/x";
  EXPECT_NE(gate.Check(r).find("Referer"), std::string::npos);
  r.referer = "http://127.0.0.1:8765/#frame=2";
  EXPECT_EQ(gate.Check(r), "");
  r.method = "GET";
  r.referer = "http://evil.example/";  // following a link is fine; the secret decides
  EXPECT_EQ(gate.Check(r), "");
  r = ok;
  r.cookie = "";
  EXPECT_NE(gate.Check(r).find("missing secret token"), std::string::npos);
  r.token_param = "s3cret";
  EXPECT_EQ(gate.Check(r), "");
  r.token_param = "s3cre";
  EXPECT_NE(gate.Check(r).find("wrong secret token"), std::string::npos);
  EXPECT_EQ(gate.SetCookieValue(), "org_annotate_8765=s3cret; Path=/; HttpOnly; SameSite=Strict");
  EXPECT_EQ(AllowedHosts("::1", {}).size(), 3u);
  EXPECT_EQ(AllowedHosts("fe80::2", {})[3], "[fe80::2]");
}

TEST(RequestBodyTest, SaysWhatWasExpectedAndWhatCame) {
  const BodyRule label{"application/octet-stream", "the label", size_t{1200}, 1 << 20};
  EXPECT_EQ(CheckBodyHeaders(label, "application/octet-stream", size_t{1200}).status, 0);
  EXPECT_EQ(CheckBodyHeaders(label, "Application/Octet-Stream; x=y", std::nullopt).status, 0);
  BodyVerdict v = CheckBodyHeaders(label, "application/x-www-form-urlencoded", size_t{1200});
  EXPECT_EQ(v.status, 415);
  EXPECT_EQ(v.message,
            "expected Content-Type application/octet-stream (the label), got 'application/x-www-form-urlencoded'");
  v = CheckBodyHeaders(label, "", size_t{1200});
  EXPECT_EQ(v.status, 415);
  EXPECT_NE(v.message.find("got none"), std::string::npos);
  v = CheckBodyHeaders(label, "application/octet-stream", size_t{57600});
  EXPECT_EQ(v.status, 413);
  EXPECT_EQ(v.message, "expected 1200 bytes (the label), got Content-Length 57600");
  const BodyRule json{"application/json", "pairs", std::nullopt, 100};
  EXPECT_EQ(CheckBodyHeaders(json, "application/json; charset=utf-8", size_t{100}).status, 0);
  EXPECT_EQ(CheckBodyHeaders(json, "application/json", size_t{101}).status, 413);
  const BodyRule none{"", "no body", std::nullopt, 0};
  EXPECT_EQ(CheckBodyHeaders(none, "", size_t{0}).status, 0);
  EXPECT_EQ(CheckBodyHeaders(none, "", std::nullopt).status, 0);
  EXPECT_EQ(CheckBodyHeaders(none, "text/plain", size_t{3}).status, 413);
  EXPECT_EQ(ParseContentLength("12"), size_t{12});
  EXPECT_FALSE(ParseContentLength("1 2"));
  EXPECT_FALSE(ParseContentLength("-1"));
  EXPECT_FALSE(ParseContentLength(""));
}

TEST(RequestBodyTest, PairsBody) {
  std::string why;
  auto pairs = ParsePairsBody(nlohmann::json::parse(R"({"pairs": [[0, 0, 39.5, 29.5]]})"), 40, 30, 40, 30, &why);
  EXPECT_EQ(why, "");
  ASSERT_EQ(pairs.size(), 1u);
  pairs = ParsePairsBody(nlohmann::json::parse(R"({"pairs": [[0, 0, 39.6, 29]]})"), 40, 30, 40, 30, &why);
  EXPECT_NE(why.find("outside its image"), std::string::npos);
  ParsePairsBody(nlohmann::json::parse(R"([1])"), 40, 30, 40, 30, &why);
  EXPECT_NE(why.find("expected {"), std::string::npos);
  EXPECT_FALSE(ParseJsonText("{", &why));
  EXPECT_NE(why.find("malformed JSON"), std::string::npos);
}

}  // namespace
}  // namespace org::annotate
