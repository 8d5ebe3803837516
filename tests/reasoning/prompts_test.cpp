#include "reasonnavi/reasoning/prompts.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace reasonnavi::reasoning {
namespace {

TEST(Prompts, EveryTemplateIsEmbeddedVersionedAndMatchesItsFile) {
  const std::filesystem::path dir = std::filesystem::path(REASONNAVI_PROMPTS_DIR);
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".txt") continue;
    ++files;
    std::ifstream in(entry.path());
    std::stringstream text;
    text << in.rdbuf();
    auto parsed = ParsePromptTemplate(entry.path().stem().string(), text.str());
    ASSERT_TRUE(parsed.has_value()) << entry.path();
    auto embedded = GetPrompt(entry.path().stem().string());
    ASSERT_TRUE(embedded.has_value()) << entry.path();
    EXPECT_EQ(embedded->version, parsed->version);
    EXPECT_EQ(embedded->body, parsed->body);
  }
  EXPECT_EQ(files, PromptNames().size());
  for (const char* name :
       {"system", "goal_object", "goal_text", "goal_image", "stage1_room", "stage2_node",
        "single_stage", "direct_coords", "discriminator", "corrective"}) {
    EXPECT_TRUE(GetPrompt(name).has_value()) << name;
  }
}

TEST(Prompts, StageOneFollowsTheDesignStructure) {
  auto t = GetPrompt("stage1_room");
  ASSERT_TRUE(t.has_value());
  for (const char* section : {"CONTEXT", "GOAL", "INSTRUCTIONS", "VERIFY", "ANSWER FORMAT"}) {
    EXPECT_NE(t->body.find(section), std::string::npos) << section;
  }
  EXPECT_NE(t->body.find("CONTAINS"), std::string::npos);
}

TEST(RenderPrompt, FillsPlaceholdersAndRejectsMissingOnes) {
  auto t = ParsePromptTemplate("t", "version: 3\nFind {{goal}} in {{n}} rooms.");
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->id(), "t@3");
  auto ok = RenderPrompt(*t, {{"goal", "a bed"}, {"n", "4"}});
  ASSERT_TRUE(ok.has_value());
  EXPECT_EQ(*ok, "Find a bed in 4 rooms.");
  auto missing = RenderPrompt(*t, {{"goal", "a bed"}});
  ASSERT_FALSE(missing.has_value());
  EXPECT_NE(missing.error().message.find("{{n}}"), std::string::npos);
}

TEST(ParsePromptTemplate, RejectsAMissingVersionLine) {
  auto bad = ParsePromptTemplate("t", "Find the goal.");
  ASSERT_FALSE(bad.has_value());
  EXPECT_EQ(bad.error().code, ErrorCode::kInvalidArgument);
  EXPECT_FALSE(ParsePromptTemplate("t", "version: zero\nx").has_value());
}

}  // namespace
}  // namespace reasonnavi::reasoning
