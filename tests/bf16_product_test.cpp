// The bfloat16 reconstruction kernel (core/src/runtime/Bf16Product.h): against the float
// product of the same rounded values (only the order of the sums may differ), and against
// the unrounded product within what rounding both factors to 8 bits of mantissa allows.
#include "runtime/Bf16Product.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mrt {
namespace {

Eigen::MatrixXf rounded(const Eigen::MatrixXf& m) {
    return m.unaryExpr([](float x) { return bf16::toFloat(bf16::fromFloat(x)); });
}

TEST(Bf16Product, RoundsToNearestEven) {
    // 1 + 2^-8 lies halfway between 1 and 1 + 2^-7: even is 1. Just past half rounds up.
    EXPECT_EQ(bf16::toFloat(bf16::fromFloat(1.0f + 0x1p-8f)), 1.0f);
    EXPECT_EQ(bf16::toFloat(bf16::fromFloat(1.0f + 0x1p-8f + 0x1p-20f)), 1.0f + 0x1p-7f);
    EXPECT_EQ(bf16::toFloat(bf16::fromFloat(1.0f + 3 * 0x1p-8f)), 1.0f + 0x1p-6f); // odd: up
    EXPECT_EQ(bf16::toFloat(bf16::fromFloat(-2.5f)), -2.5f); // exact values stay
    EXPECT_EQ(bf16::fromFloat(0.0f), 0);
}

TEST(Bf16Product, MatchesTheRoundedFloatProductForEveryShape) {
    // The reconstruction's shapes: a module's vertices tall (not a multiple of 16), k + f S
    // deep (odd when k is), a slice's cells wide; and small ones that end in every remainder.
    for (int rows : {1, 15, 16, 17, 64, 70, 130, 325})
        for (int inner : {1, 2, 16, 17, 38, 80, 87})
            for (int cols : {0, 1, 2, 3, 5, 6, 7, 8, 9, 13, 48}) {
                const Eigen::MatrixXf a = Eigen::MatrixXf::Random(rows, inner);
                const Eigen::MatrixXf state = Eigen::MatrixXf::Random(inner + 5, std::max(cols, 1));
                const auto b = state.bottomRows(inner).leftCols(cols); // strided, as x is
                const bf16::PackedMatrix packed = bf16::pack(a);
                Eigen::MatrixXf out = Eigen::MatrixXf::Constant(rows + 3, cols, std::nanf(""));
                auto block = out.topRows(rows);
                bf16::setProduct(packed, b, block);
                const Eigen::MatrixXf exact = a * b;
                const Eigen::MatrixXf same = rounded(a) * rounded(Eigen::MatrixXf(b));
                // |a| |b| per entry: the scale of every bound.
                const Eigen::MatrixXf scale = a.cwiseAbs() * Eigen::MatrixXf(b).cwiseAbs();
                for (int j = 0; j < cols; ++j)
                    for (int i = 0; i < rows; ++i) {
                        const float s = scale(i, j) + 1e-30f;
                        // Same factors: float sums in another order, inner * 2^-24 at most.
                        ASSERT_LE(std::abs(block(i, j) - same(i, j)), inner * 0x1p-23f * s)
                            << rows << " x " << inner << " x " << cols << " at " << i << ", " << j;
                        // Each factor within 2^-8 of itself (8 bits of significand, rounded
                        // to nearest): each product within 2^-7 + 2^-16 of |a| |b|.
                        ASSERT_LE(std::abs(block(i, j) - exact(i, j)), 0x1p-7f * 1.01f * s)
                            << rows << " x " << inner << " x " << cols;
                    }
                for (int j = 0; j < cols; ++j) // nothing below the block is written
                    for (int i = rows; i < rows + 3; ++i)
                        ASSERT_TRUE(std::isnan(out(i, j)));
            }
}

TEST(Bf16Product, AddProductAddsToWhatIsThere) {
    // out += A B (the probes' state product adds onto their exact direct term): the same
    // product as setProduct, plus what out held, rounded once more in float; rows past the
    // block untouched.
    for (int rows : {9, 16, 17, 576})
        for (int cols : {1, 3, 7, 24}) {
            const int inner = 53;
            const Eigen::MatrixXf a = Eigen::MatrixXf::Random(rows, inner);
            const Eigen::MatrixXf b = Eigen::MatrixXf::Random(inner, cols);
            const Eigen::MatrixXf before = Eigen::MatrixXf::Random(rows, cols);
            const bf16::PackedMatrix packed = bf16::pack(a);
            Eigen::MatrixXf product(rows, cols);
            bf16::setProduct(packed, b, product);
            Eigen::MatrixXf out = Eigen::MatrixXf::Constant(rows + 2, cols, std::nanf(""));
            out.topRows(rows) = before;
            auto block = out.topRows(rows);
            bf16::addProduct(packed, b, block);
            const Eigen::MatrixXf scale = a.cwiseAbs() * b.cwiseAbs() + before.cwiseAbs();
            for (int j = 0; j < cols; ++j) {
                for (int i = 0; i < rows; ++i)
                    ASSERT_LE(std::abs(out(i, j) - (before(i, j) + product(i, j))),
                              inner * 0x1p-23f * scale(i, j) + 1e-30f)
                        << rows << " x " << cols << " at " << i << ", " << j;
                for (int i = rows; i < rows + 2; ++i)
                    ASSERT_TRUE(std::isnan(out(i, j)));
            }
        }
}

} // namespace
} // namespace mrt
