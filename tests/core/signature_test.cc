#include "core/signature.h"

#include <gtest/gtest.h>

#include "core/distance.h"

namespace headtrack {
namespace {

TEST(Signature, OfATinyImageMatchesHandComputedSums) {
  // 2 rows x 3 columns, one background pixel. K = 3 m.
  DepthImage img(2, 3);
  img << 1.0f, 2.0f, 0.0f,
         1.5f, 1.0f, 2.5f;
  Signature s;
  ComputeSignature(img, Window{1, 2, 3, 4}, SignatureOptions{3.0}, &s);
  // Rows: (3-1)+(3-2) = 3; (3-1.5)+(3-1)+(3-2.5) = 4.
  ASSERT_EQ(s.rows.size(), 2u);
  EXPECT_FLOAT_EQ(s.rows[0], 3.0f);
  EXPECT_FLOAT_EQ(s.rows[1], 4.0f);
  // Columns: 2+1.5 = 3.5; 1+2 = 3; 0.5.
  ASSERT_EQ(s.cols.size(), 3u);
  EXPECT_FLOAT_EQ(s.cols[0], 3.5f);
  EXPECT_FLOAT_EQ(s.cols[1], 3.0f);
  EXPECT_FLOAT_EQ(s.cols[2], 0.5f);
  // Mean of {1,2,1.5,1,2.5} = 1.6 m; population sd = sqrt(0.34) m.
  EXPECT_NEAR(s.mean_cm, 160.0f, 1e-3);
  EXPECT_NEAR(s.stddev_cm, 100.0f * std::sqrt(0.34f), 1e-2);
  EXPECT_EQ(s.window.x1, 3);
}

TEST(Signature, MedianSignBitsMarkValuesAboveAndBelowTheMedian) {
  // Median of {1, 5, 3} is 3: signs +, -, 0 -> (-1, +1, 0).
  SignBits b = MedianSignBits({1.f, 5.f, 3.f});
  EXPECT_EQ(b.pos[0], 0b010u);
  EXPECT_EQ(b.neg[0], 0b001u);
  // Even length: the median is the mean of the middle two, (2+4)/2 = 3.
  SignBits e = MedianSignBits({4.f, 1.f, 2.f, 9.f});
  EXPECT_EQ(e.pos[0], 0b1001u);
  EXPECT_EQ(e.neg[0], 0b0110u);
}

TEST(Signature, SignProfileDistanceCountsOneForZeroAgainstSignAndTwoForOppositeSigns) {
  SignBits a, b;
  // a = (+, -, 0, +), b = (-, -, +, 0)  ->  |+ - -| = 2, 0, |0 - +| = 1, |+ - 0| = 1 : total 4.
  a.pos[0] = 0b1001;
  a.neg[0] = 0b0010;
  b.pos[0] = 0b0100;
  b.neg[0] = 0b0011;
  EXPECT_EQ(SignProfileDistance(a, b, 1), 4);
  EXPECT_EQ(SignProfileDistance(a, a, 1), 0);
}

TEST(Distance, AddsEveryTermWithItsConstant) {
  Signature a, b;
  a.mean_cm = 100;
  b.mean_cm = 110;    // |dm| = 10 -> K1*10 = 1
  a.stddev_cm = 5;
  b.stddev_cm = 25;   // |ds| = 20 -> K2*20 = 2
  a.window = Window{0, 0, 10, 10};
  b.window = Window{3, 4, 10, 10};  // ||dw|| = 5 -> K3*5 = 0.5
  a.row_bits.pos[0] = 0b1;          // rows differ in one place by 1 -> K4*1 = 1
  a.col_bits.pos[0] = 0b1;
  b.col_bits.neg[0] = 0b1;          // cols opposite in one place -> K5*2 = 2
  DistanceOptions k;                // the paper's typical constants
  k.k1_mean = 0.1;
  k.k2_stddev = 0.1;
  k.k3_window = 0.1;
  k.k4_rows = 1.0;
  k.k5_cols = 1.0;
  EXPECT_NEAR(SignatureDistance(a, b, k, /*use_window=*/true, 1), 1 + 2 + 0.5 + 1 + 2, 1e-5);
  EXPECT_NEAR(SignatureDistance(a, b, k, /*use_window=*/false, 1), 1 + 2 + 1 + 2, 1e-5);
}

}  // namespace
}  // namespace headtrack
