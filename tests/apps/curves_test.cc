// The run's curves (apps/curves.h): scripts/plot_run.py draws a PNG of a
// metrics file with both phases and an evaluation, and a failure comes back
// as a reason instead of an exception.
#include "apps/curves.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "testing.h"

namespace budvln::apps {
namespace {

TEST(CurvesTest, DrawsBothPhasesAndTheEvaluations) {
  testing::TempDir dir;
  std::string lines;
  for (int u = 1; u <= 20; ++u) {
    lines += "{\"phase\": \"pretrain\", \"update\": " + std::to_string(u) +
             ", \"env_steps\": " + std::to_string(100 * u) +
             ", \"loss\": {\"total\": 1.0, \"il\": 1.0}, \"routes\": {\"demos\": 4}}\n";
  }
  lines +=
      "{\"phase\": \"eval\", \"tag\": \"pretrained\", \"split\": \"val_unseen\", "
      "\"metrics\": {\"sr\": 0.25, \"spl\": 0.2}, \"ci95\": {\"sr\": [0.1, 0.4], "
      "\"spl\": [0.1, 0.3]}}\n";
  for (int u = 1; u <= 10; ++u) {
    lines += "{\"phase\": \"finetune\", \"update\": " + std::to_string(u) +
             ", \"env_steps\": " + std::to_string(2000 + 100 * u) +
             ", \"loss\": {\"total\": 0.5, \"grpo\": 0.2, \"rect\": 0.3}, \"kl\": 0.01}\n";
  }
  testing::WriteText(dir / "metrics.jsonl", lines);
  EXPECT_EQ(WriteCurvesPng(dir.path()), "");
  const cv::Mat img = cv::imread((dir / "curves.png").string());
  ASSERT_FALSE(img.empty());
  EXPECT_GT(img.cols, img.rows / 2) << "two columns, one per phase";
}

TEST(CurvesTest, AFailureIsAReasonNotAnException) {
  testing::TempDir dir;  // no metrics.jsonl
  const std::string why = WriteCurvesPng(dir.path());
  EXPECT_NE(why.find("has no metrics.jsonl"), std::string::npos) << why;
}

}  // namespace
}  // namespace budvln::apps
