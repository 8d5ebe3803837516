#include "reasonnavi/core/result.hpp"

#include <gtest/gtest.h>

#include <memory>

namespace reasonnavi {
namespace {

Result<int> Half(int x) {
  if (x % 2 != 0) return MakeError(ErrorCode::kInvalidArgument, "odd value ", x);
  return x / 2;
}

Result<int> Quarter(int x) {
  RN_ASSIGN_OR_RETURN(int half, Half(x));
  RN_ASSIGN_OR_RETURN(int quarter, Half(half));
  return quarter;
}

Status CheckEven(int x) {
  RN_RETURN_IF_ERROR(Half(x));
  return OkStatus();
}

TEST(Result, HoldsValueOrError) {
  EXPECT_EQ(*Half(8), 4);
  const auto odd = Half(3);
  ASSERT_FALSE(odd.has_value());
  EXPECT_EQ(odd.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(odd.error().message, "odd value 3");
}

TEST(Result, MacrosPropagateTheFirstError) {
  EXPECT_EQ(*Quarter(8), 2);
  EXPECT_EQ(Quarter(6).error().message, "odd value 3");
  EXPECT_TRUE(CheckEven(2).has_value());
  EXPECT_FALSE(CheckEven(1).has_value());
}

TEST(Result, WithContextPrefixesMessage) {
  const Error e = WithContext(MakeError(ErrorCode::kNotFound, "no file"), "loading a.yaml");
  EXPECT_EQ(ToString(e), "not_found: loading a.yaml: no file");
}

TEST(Result, SupportsMoveOnlyValues) {
  Result<std::unique_ptr<int>> r = std::make_unique<int>(5);
  ASSERT_TRUE(r);
  std::unique_ptr<int> p = std::move(r).value();
  EXPECT_EQ(*p, 5);
}

TEST(Result, ValueOrFallsBackOnError) {
  EXPECT_EQ(Half(3).value_or(-1), -1);
  EXPECT_EQ(Half(4).value_or(-1), 2);
}

}  // namespace
}  // namespace reasonnavi
