// The edge's one error convention (result.hpp): a Result holds a value or an Error, never both.
#include "edgegrasp/int8/result.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace edgegrasp::int8 {
namespace {

TEST(Result, Value_IsOkAndHoldsIt) {
  Result<std::unique_ptr<int>> r = std::make_unique<int>(7);  // move-only values too
  ASSERT_TRUE(r);
  EXPECT_EQ(**r, 7);
  EXPECT_EQ(r.error().code, ErrorCode::kOk);
  const std::unique_ptr<int> taken = std::move(r).value();
  EXPECT_EQ(*taken, 7);
}

TEST(Result, Error_IsNotOkAndDescribesWhereAndWhat) {
  const Result<int> r = Error{ErrorCode::kFieldOutOfRange, "op 0 (CONV)", "k_h 17 outside [1, 16]"};
  EXPECT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kFieldOutOfRange);
  EXPECT_EQ(r.error().describe(), "op 0 (CONV): k_h 17 outside [1, 16]");
  const Error bare{ErrorCode::kInvalidArgument, "", "no where"};
  EXPECT_EQ(bare.describe(), "no where");
}

TEST(Result, Void_IsOkByDefaultOrHoldsTheError) {
  const Result<void> done;
  EXPECT_TRUE(done);
  EXPECT_EQ(done.error().code, ErrorCode::kOk);
  const Result<void> refused = Error{ErrorCode::kCodingFailed, "jpeg:q75", "tjCompress2: oops"};
  EXPECT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::kCodingFailed);
  EXPECT_EQ(refused.error().describe(), "jpeg:q75: tjCompress2: oops");
}

TEST(Result, CodeNames_AreDistinct) {
  std::vector<std::string_view> names;
  for (int e = 0; e <= static_cast<int>(ErrorCode::kNotConverged); ++e) {
    names.push_back(to_string(static_cast<ErrorCode>(e)));
    EXPECT_NE(names.back(), "unknown error") << e;
  }
  std::sort(names.begin(), names.end());
  EXPECT_EQ(std::adjacent_find(names.begin(), names.end()), names.end());
}

}  // namespace
}  // namespace edgegrasp::int8
