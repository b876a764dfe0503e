#pragma once
// out += A B for the bounce loop's products: A an operator of 16 to 64 rows (a multiple of
// 16), column-major and contiguous; B and out column blocks. Eigen's general product packs A
// into a buffer on every call, and at these sizes (a 32 x 32 operator, a few dozen columns)
// packing and blocking cost a tenth of the work; here A's columns are read straight from it
// and every accumulator stays in a register.

#include <Eigen/Core>

#include "runtime/Lanes16.h"

namespace mrt::small_product {

using lanes::Lanes16;
using lanes::load;
using lanes::store;

/// C columns of out (16 R rows) += A B.
template <int R, int C>
[[gnu::always_inline]] inline void columns(const float* a, int inner, const float* b,
                                           Eigen::Index ldb, float* out, Eigen::Index ldo) {
    Lanes16 acc[C][R];
    for (int c = 0; c < C; ++c)
        for (int r = 0; r < R; ++r)
            acc[c][r] = load(out + c * ldo + 16 * r);
    for (int i = 0; i < inner; ++i) {
        Lanes16 column[R];
        for (int r = 0; r < R; ++r)
            column[r] = load(a + (i * R + r) * 16);
        for (int c = 0; c < C; ++c) {
            const float x = b[c * ldb + i];
            for (int r = 0; r < R; ++r)
                acc[c][r] += column[r] * x;
        }
    }
    for (int c = 0; c < C; ++c)
        for (int r = 0; r < R; ++r)
            store(out + c * ldo + 16 * r, acc[c][r]);
}

template <int R>
void product(const float* a, int inner, const float* b, Eigen::Index ldb, float* out,
             Eigen::Index ldo, Eigen::Index cols) {
    constexpr int C = R <= 2 ? 4 : 2; // accumulators: 8 registers of 16 floats
    Eigen::Index j = 0;
    for (; j + C <= cols; j += C)
        columns<R, C>(a, inner, b + j * ldb, ldb, out + j * ldo, ldo);
    for (; j < cols; ++j)
        columns<R, 1>(a, inner, b + j * ldb, ldb, out + j * ldo, ldo);
}

/// out += a * b. False (nothing done) when a's rows are not 16 to 64 in steps of 16: the
/// caller then uses Eigen.
template <typename B, typename Out>
bool addProduct(const Eigen::MatrixXf& a, const B& b, Out&& out) {
    const Eigen::Index rows = a.rows();
    if (rows % 16 != 0 || rows < 16 || rows > 64 || b.innerStride() != 1 || out.innerStride() != 1)
        return false;
    const int inner = static_cast<int>(a.cols());
    const float* pa = a.data();
    const float* pb = b.data();
    float* po = out.data();
    const Eigen::Index ldb = b.outerStride(), ldo = out.outerStride(), cols = b.cols();
    switch (rows / 16) {
    case 1: product<1>(pa, inner, pb, ldb, po, ldo, cols); break;
    case 2: product<2>(pa, inner, pb, ldb, po, ldo, cols); break;
    case 3: product<3>(pa, inner, pb, ldb, po, ldo, cols); break;
    default: product<4>(pa, inner, pb, ldb, po, ldo, cols); break;
    }
    return true;
}

} // namespace mrt::small_product
