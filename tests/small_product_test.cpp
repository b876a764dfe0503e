// The bounce loop's small product kernel (core/src/runtime/SmallProduct.h) against Eigen:
// every operator height it takes, column counts that leave remainders, a strided right-hand
// side (a block of a taller state matrix, as the loop passes it), and accumulation into out.
#include "runtime/SmallProduct.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace mrt {
namespace {

/// Largest |entry|, 0 for an empty matrix (Eigen's maxCoeff needs one entry).
float maxAbs(const Eigen::MatrixXf& m) { return m.size() == 0 ? 0.0f : m.cwiseAbs().maxCoeff(); }

TEST(SmallProduct, MatchesEigenForEveryOperatorHeightAndColumnCount) {
    for (int rows : {16, 32, 48, 64})
        for (int cols : {0, 1, 2, 3, 4, 5, 7, 9, 48}) {
            const Eigen::MatrixXf a = Eigen::MatrixXf::Random(rows, rows);
            // The fields are the bottom rows of a taller state: outer stride > rows. (One
            // column at least: a block of an empty matrix offsets a null pointer.)
            const Eigen::MatrixXf state = Eigen::MatrixXf::Random(rows + 22, std::max(cols, 1));
            const auto b = state.bottomRows(rows).leftCols(cols);
            Eigen::MatrixXf out = Eigen::MatrixXf::Random(rows, cols);
            const Eigen::MatrixXf expected = out + a * b;
            ASSERT_TRUE(small_product::addProduct(a, b, out));
            // Float sums of 16 to 64 products of values in [-1, 1] in another order: each
            // entry agrees to a few ulps of the largest partial sum (|sum| <= rows).
            const float tolerance = 1e-6f * float(rows);
            EXPECT_LE(maxAbs(out - expected), tolerance)
                << rows << " rows, " << cols << " columns";
        }
}

TEST(SmallProduct, WritesIntoAColumnBlockOnly) {
    const Eigen::MatrixXf a = Eigen::MatrixXf::Random(32, 32);
    const Eigen::MatrixXf b = Eigen::MatrixXf::Random(32, 5);
    Eigen::MatrixXf wide = Eigen::MatrixXf::Zero(32, 11);
    ASSERT_TRUE(small_product::addProduct(a, b, wide.middleCols(3, 5)));
    const Eigen::MatrixXf expected = a * b;
    EXPECT_LE(maxAbs(wide.middleCols(3, 5) - expected), 32e-6f);
    EXPECT_EQ(maxAbs(wide.leftCols(3)), 0.0f);
    EXPECT_EQ(maxAbs(wide.rightCols(3)), 0.0f);
}

TEST(SmallProduct, LeavesOtherHeightsToEigen) {
    for (int rows : {8, 22, 80}) {
        const Eigen::MatrixXf a = Eigen::MatrixXf::Random(rows, rows);
        const Eigen::MatrixXf b = Eigen::MatrixXf::Random(rows, 3);
        Eigen::MatrixXf out = Eigen::MatrixXf::Zero(rows, 3);
        EXPECT_FALSE(small_product::addProduct(a, b, out)) << rows;
        EXPECT_EQ(maxAbs(out), 0.0f); // untouched
    }
}

} // namespace
} // namespace mrt
