#include <gtest/gtest.h>

#include <string>

#include "reasonnavi/cache/decision_store.hpp"

namespace reasonnavi::cache {
namespace {

TEST(RedactSecrets, RemovesHeaderLineValuesCaseInsensitively) {
  const std::string text =
      "POST /v1/chat/completions HTTP/1.1\r\nAuthorization: Bearer sk-proj-ABCDEF123456\r\n"
      "X-Api-Key: sk-ant-api03-xyz\r\nx-goog-api-key:AIzaSyQQQ\r\nContent-Type: "
      "application/json\r\n";
  const std::string out = RedactSecrets(text);
  EXPECT_EQ(out.find("sk-proj-ABCDEF123456"), std::string::npos) << out;
  EXPECT_EQ(out.find("sk-ant-api03-xyz"), std::string::npos) << out;
  EXPECT_EQ(out.find("AIzaSyQQQ"), std::string::npos) << out;
  EXPECT_NE(out.find("Authorization: [REDACTED]\r\n"), std::string::npos) << out;
  EXPECT_NE(out.find("Content-Type: application/json"), std::string::npos) << out;
}

TEST(RedactSecrets, RemovesJsonMemberValues) {
  const std::string text =
      R"({"headers":{"authorization":"Bearer sk-1234567890","x-api-key" : "abc\"def"},)"
      R"("model":"gpt-4o","list":["Authorization: Bearer tok-99999"]})";
  const std::string out = RedactSecrets(text);
  EXPECT_EQ(out, R"({"headers":{"authorization":"[REDACTED]","x-api-key" : "[REDACTED]"},)"
                 R"("model":"gpt-4o","list":["Authorization: [REDACTED]"]})");
}

TEST(RedactSecrets, RemovesKeyQueryParameters) {
  const std::string url =
      "https://generativelanguage.googleapis.com/v1beta/models/gemini-2.5-pro:generateContent?"
      "alt=sse&key=AIzaSyABCDEF&x=1";
  EXPECT_EQ(RedactSecrets(url),
            "https://generativelanguage.googleapis.com/v1beta/models/gemini-2.5-pro:"
            "generateContent?alt=sse&key=[REDACTED]&x=1");
  EXPECT_EQ(RedactSecrets("GET /x?api_key=s3cr3t#frag"), "GET /x?api_key=[REDACTED]#frag");
  // Not a query parameter: left alone.
  EXPECT_EQ(RedactSecrets(R"({"cache_key=abc":1, "monkey=1"})"),
            R"({"cache_key=abc":1, "monkey=1"})");
}

TEST(RedactSecrets, RemovesKnownSecretValuesAnywhere) {
  const std::vector<std::string> secrets = {"sk-live-0123456789", "ab"};
  const std::string out = RedactSecrets(
      "error: invalid key sk-live-0123456789 (sk-live-0123456789); ab stays", secrets);
  EXPECT_EQ(out, "error: invalid key [REDACTED] ([REDACTED]); ab stays");
}

TEST(RedactSecrets, LeavesTextWithoutSecretsUnchangedAndIsIdempotent) {
  const std::string text = R"({"model":"gpt-4o","messages":[{"role":"user","content":"Room 3"}]})";
  EXPECT_EQ(RedactSecrets(text), text);
  const std::string once = RedactSecrets("Authorization: Bearer x1\nkey: v");
  EXPECT_EQ(RedactSecrets(once), once);
  EXPECT_EQ(RedactSecrets(""), "");
}

}  // namespace
}  // namespace reasonnavi::cache
