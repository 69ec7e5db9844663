// AUTO never drops LOCAL silently: where this build cannot run it (no OpenCV DNN: the cross
// builds) or the detector does not load, local_option_for_auto logs local_unavailable once, with
// the reason, and returns it; local_support() says whether the build has LOCAL at all.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>

#include "edgegrasp/edge_fw/app/local_detector.hpp"

namespace edgegrasp::edge_fw::app {
namespace {

// What `write` printed on a temporary FILE.
template <class Write>
std::string logged(Write write) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::tmpfile(), &std::fclose);
  if (!f) return "<no tmpfile>";
  write(f.get());
  std::rewind(f.get());
  std::string text;
  for (int c = std::fgetc(f.get()); c != EOF; c = std::fgetc(f.get())) {
    text += static_cast<char>(c);
  }
  return text;
}

TEST(LocalOption, Support_SaysWhyWhenTheBuildHasNoLocal) {
  const auto support = local_support();
  EXPECT_EQ(support.ok(), have_local());
  if (!have_local()) {
    EXPECT_EQ(support.error().code, int8::ErrorCode::kUnavailable);
    EXPECT_EQ(support.error().describe(),
              "local: this build has no OpenCV DNN (the LOCAL scheme needs it)");
  }
}

TEST(LocalOption, Unavailable_IsLoggedOnceWithTheReasonAndReturned) {
  int8::Result<std::unique_ptr<LocalDetector>> offered =
      int8::Error{int8::ErrorCode::kInvalidArgument, "", "unset"};
  const std::string log = logged([&](std::FILE* f) {
    offered = local_option_for_auto("/nonexistent/edgegrasp-detector", 240, 320, 1, f);
  });
  ASSERT_FALSE(offered);
  EXPECT_EQ(offered.error().where, "local");
  if (have_local()) {
    EXPECT_EQ(offered.error().code, int8::ErrorCode::kUnreadable);  // the detector did not load
    EXPECT_NE(offered.error().message.find("/nonexistent/edgegrasp-detector"), std::string::npos)
        << offered.error().message;
  } else {
    EXPECT_EQ(offered.error().code, int8::ErrorCode::kUnavailable);  // the build has no LOCAL
    EXPECT_EQ(offered.error().describe(), local_support().error().describe());
  }
  EXPECT_EQ(log,
            "{\"event\":\"local_unavailable\",\"why\":\"" + offered.error().describe() + "\"}\n");
}

TEST(LocalOption, NoLog_StillReturnsTheReason) {
  const auto offered =
      local_option_for_auto("/nonexistent/edgegrasp-detector", 240, 320, 1, nullptr);
  ASSERT_FALSE(offered);
  EXPECT_FALSE(offered.error().message.empty());
}

}  // namespace
}  // namespace edgegrasp::edge_fw::app
