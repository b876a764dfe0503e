// The relight's product kernel (core/src/runtime/SmallProduct.h) against Eigen: heights that
// fill whole vectors and heights that end in a partial one, column counts that leave
// remainders, strided blocks (as the solver passes them), accumulation and assignment.
#include "runtime/SmallProduct.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace mrt {
namespace {

/// Largest |entry|, 0 for an empty matrix (Eigen's maxCoeff needs one entry).
float maxAbs(const Eigen::MatrixXf& m) { return m.size() == 0 ? 0.0f : m.cwiseAbs().maxCoeff(); }

TEST(SmallProduct, MatchesEigenForEveryOperatorHeightAndColumnCount) {
    // The bounce loop's operators (16 to 64 rows, square), k = 22 projections (38 to 86
    // rows) and heights that end in a partial vector or span several row blocks.
    for (int rows : {1, 8, 15, 16, 22, 32, 38, 48, 64, 70, 80, 86, 130})
        for (int cols : {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 14, 15, 48}) {
            const int inner = rows % 3 == 0 ? 316 : rows; // a projection's depth, or square
            const Eigen::MatrixXf a = Eigen::MatrixXf::Random(rows, inner);
            // The fields are the bottom rows of a taller state: outer stride > rows. (One
            // column at least: a block of an empty matrix offsets a null pointer.)
            const Eigen::MatrixXf state = Eigen::MatrixXf::Random(inner + 22, std::max(cols, 1));
            const auto b = state.bottomRows(inner).leftCols(cols);
            Eigen::MatrixXf out = Eigen::MatrixXf::Random(rows, cols);
            const Eigen::MatrixXf expected = out + a * b;
            small_product::addProduct(a, b, out);
            // Float sums of `inner` products of values in [-1, 1] in another order: each
            // entry agrees to a few ulps of the largest partial sum (|sum| <= inner).
            const float tolerance = 1e-6f * float(inner);
            EXPECT_LE(maxAbs(out - expected), tolerance)
                << rows << " rows, " << cols << " columns";
            // out = a b reads nothing of out: NaN there would show.
            Eigen::MatrixXf set = Eigen::MatrixXf::Constant(rows, cols, std::nanf(""));
            small_product::setProduct(a, b, set);
            EXPECT_LE(maxAbs(set - a * b), tolerance) << rows << " rows, " << cols << " columns";
        }
}

TEST(SmallProduct, TakesBlocksOfTallerOperators) {
    // A projection's top rows (depth 0: only the k coefficient rows) and a reconstruction's
    // left columns: A's column stride is the whole operator's height.
    const Eigen::MatrixXf project = Eigen::MatrixXf::Random(48, 316);
    const Eigen::MatrixXf ed = Eigen::MatrixXf::Random(316, 6);
    Eigen::MatrixXf y(22, 6);
    small_product::setProduct(project.topRows(22), ed, y);
    EXPECT_LE(maxAbs(y - project.topRows(22) * ed), 316e-6f);
    const Eigen::MatrixXf reconstruct = Eigen::MatrixXf::Random(316, 48);
    const Eigen::MatrixXf xs = Eigen::MatrixXf::Random(16, 5);
    Eigen::MatrixXf e(316, 5);
    small_product::setProduct(reconstruct.leftCols(16), xs, e);
    EXPECT_LE(maxAbs(e - reconstruct.leftCols(16) * xs), 16e-6f);
}

TEST(SmallProduct, WritesNothingBelowAPartialLastVector) {
    // 22 rows: the last vector holds 6 rows, stored under a mask. The rows below, in the
    // same column, belong to someone else (the fields under a state's coefficients).
    const Eigen::MatrixXf a = Eigen::MatrixXf::Random(22, 22);
    const Eigen::MatrixXf b = Eigen::MatrixXf::Random(22, 5);
    Eigen::MatrixXf state = Eigen::MatrixXf::Constant(22 + 32, 5, 7.0f);
    small_product::setProduct(a, b, state.topRows(22));
    EXPECT_LE(maxAbs(state.topRows(22) - a * b), 22e-6f);
    EXPECT_EQ(state.bottomRows(32).minCoeff(), 7.0f);
    EXPECT_EQ(state.bottomRows(32).maxCoeff(), 7.0f);
}

TEST(SmallProduct, WritesIntoAColumnBlockOnly) {
    const Eigen::MatrixXf a = Eigen::MatrixXf::Random(32, 32);
    const Eigen::MatrixXf b = Eigen::MatrixXf::Random(32, 5);
    Eigen::MatrixXf wide = Eigen::MatrixXf::Zero(32, 11);
    small_product::addProduct(a, b, wide.middleCols(3, 5));
    const Eigen::MatrixXf expected = a * b;
    EXPECT_LE(maxAbs(wide.middleCols(3, 5) - expected), 32e-6f);
    EXPECT_EQ(maxAbs(wide.leftCols(3)), 0.0f);
    EXPECT_EQ(maxAbs(wide.rightCols(3)), 0.0f);
}

} // namespace
} // namespace mrt
