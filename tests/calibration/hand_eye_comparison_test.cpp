// dock6d's hand-eye against the five cv::calibrateHandEye methods on the
// same data (10 seeds, projected corners + 0.3 px noise): at least as
// accurate as the best of them in rotation and in translation, with exact
// and with noisy robot poses (the medians over the seeds; the worst seeds
// are in the table, docs/performance.md).
#include "calibration/hand_eye_comparison.hpp"

#include <gtest/gtest.h>

#include <iostream>

namespace dock6d::calibration {
namespace {

TEST(HandEyeComparison, Dock6dIsAtLeastAsAccurateAsTheBestOpenCvMethod) {
  HandEyeComparisonOptions o;
  o.seeds = 10;
  const auto rows = compare_hand_eye(o);
  std::cout << hand_eye_table_markdown(rows);
  ASSERT_EQ(rows.size(), 7u);
  ASSERT_EQ(rows[0].method, "dock6d");
  auto best = [&](auto member) {
    double b = 1e9;
    for (std::size_t i = 2; i < rows.size(); ++i) b = std::min(b, median_of(rows[i].*member));
    return b;
  };
  EXPECT_LE(median_of(rows[0].rotation_exact_deg), best(&HandEyeComparisonRow::rotation_exact_deg));
  EXPECT_LE(median_of(rows[0].translation_exact_mm),
            best(&HandEyeComparisonRow::translation_exact_mm));
  EXPECT_LE(median_of(rows[0].rotation_noisy_deg), best(&HandEyeComparisonRow::rotation_noisy_deg));
  EXPECT_LE(median_of(rows[0].translation_noisy_mm),
            best(&HandEyeComparisonRow::translation_noisy_mm));
}

}  // namespace
}  // namespace dock6d::calibration
