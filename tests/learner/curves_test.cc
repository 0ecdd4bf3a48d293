#include "learner/curves.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "testing.h"

namespace budvln::learner {
namespace {

TEST(CurvesTest, ReadsNestedSeriesAndDrawsAPng) {
  testing::TempDir dir;
  testing::WriteText(dir / "metrics.jsonl",
                     "{\"update\": 1, \"loss\": {\"grpo\": 0.5}}\n"
                     "{\"update\": 2, \"loss\": {\"grpo\": 0.25}, \"sr\": 0.1}\n"
                     "{\"update\": 3, \"loss\": {\"rect\": 1.0}}\n");
  const auto pts = ReadSeries(dir / "metrics.jsonl", "update", "loss.grpo");
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_EQ(pts[1], (std::pair<double, double>{2.0, 0.25}));
  WriteCurvesPng(dir / "metrics.jsonl", "update", {{"loss.grpo", ""}, {"sr", "SR"}, {"nope", ""}},
                 dir / "curves.png");
  const cv::Mat img = cv::imread((dir / "curves.png").string());
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 3 * 420);
  EXPECT_EQ(img.rows, 260);
}

TEST(CurvesTest, MalformedLineIsNamed) {
  testing::TempDir dir;
  testing::WriteText(dir / "m.jsonl", "{\"update\": 1}\n{oops\n");
  try {
    ReadSeries(dir / "m.jsonl", "update", "x");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("m.jsonl:2:"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace budvln::learner
