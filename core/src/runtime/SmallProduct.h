#pragma once
// out = A B or out += A B for the relight's products, all of them small in one dimension:
// the bounce loop's exchange and carry (a 16 to 64 row operator, a few dozen columns), the
// projection (up to 86 rows, a module's vertices deep) and the reconstruction (a module's
// vertices tall, k + fields deep). Eigen's general product packs A into a buffer on every
// call, and at these sizes packing and blocking cost a tenth of the work or more; here A's
// columns are read where they are and every accumulator stays in a register.
//
// A is column-major with unit inner stride (a matrix or a block of one); B and out are
// column blocks. Rows go in blocks of up to 64 (four vectors of 16); a height that is not a
// multiple of 16 ends in a partial vector, loaded and stored under a mask. The loops over a
// tile's registers are unrolled by pragma: at -O2 (RelWithDebInfo, CMake's default here)
// GCC leaves them rolled, the accumulators go to memory and the kernel runs 3x slower.

#include <Eigen/Core>

#include "mrt/util/Check.h"
#include "runtime/Lanes16.h"

namespace mrt::small_product {

using lanes::Lanes16;

/// C columns of one row block (R vectors, the last holding `last` rows when Masked) of out:
/// out (=, or += when Add) A B. `a` points at the block's first row, lda apart per column.
template <int R, int C, bool Masked, bool Add>
[[gnu::always_inline]] inline void columns(const float* a, Eigen::Index lda, int inner,
                                           const float* b, Eigen::Index ldb, float* out,
                                           Eigen::Index ldo, int last) {
    auto loadRow = [&](const float* p, int r) {
        return Masked && r == R - 1 ? lanes::loadFirst(p, last) : lanes::load(p);
    };
    Lanes16 acc[C][R];
    #pragma GCC unroll 8
    for (int c = 0; c < C; ++c)
        #pragma GCC unroll 8
        for (int r = 0; r < R; ++r)
            acc[c][r] = Add ? loadRow(out + c * ldo + 16 * r, r) : Lanes16{};
    for (int i = 0; i < inner; ++i) {
        Lanes16 column[R];
        #pragma GCC unroll 8
        for (int r = 0; r < R; ++r)
            column[r] = loadRow(a + i * lda + 16 * r, r);
        #pragma GCC unroll 8
        for (int c = 0; c < C; ++c) {
            const float x = b[c * ldb + i];
            #pragma GCC unroll 8
            for (int r = 0; r < R; ++r)
                acc[c][r] += column[r] * x;
        }
    }
    #pragma GCC unroll 8
    for (int c = 0; c < C; ++c)
        #pragma GCC unroll 8
        for (int r = 0; r < R; ++r) {
            float* p = out + c * ldo + 16 * r;
            if (Masked && r == R - 1)
                lanes::storeFirst(p, acc[c][r], last);
            else
                lanes::store(p, acc[c][r]);
        }
}

/// body.template operator()<N>() with N == count, for a count from 1 to Max known only at run
/// time: a row block's last columns go in one pass over A, as one tile of that many, where
/// one column at a time would read A again for each with one FMA per load (the bounce loop's
/// runs of 8 columns over a 32-row exchange leave 2 after 6).
template <int Max, typename Body>
[[gnu::always_inline]] inline void withColumnCount(int count, Body&& body) {
    if constexpr (Max > 0) {
        if (count == Max)
            body.template operator()<Max>();
        else
            withColumnCount<Max - 1>(count, body);
    }
}

/// Every column of one row block, C at a time: as many accumulators as registers allow
/// (12 to 16 of the 32), fewer columns when the block is taller.
template <int R, bool Masked, bool Add>
void rowBlock(const float* a, Eigen::Index lda, int inner, const float* b, Eigen::Index ldb,
              float* out, Eigen::Index ldo, Eigen::Index cols, int last) {
    constexpr int C = R == 1 ? 8 : R == 2 ? 6 : 4;
    Eigen::Index j = 0;
    for (; j + C <= cols; j += C)
        columns<R, C, Masked, Add>(a, lda, inner, b + j * ldb, ldb, out + j * ldo, ldo, last);
    if (j < cols)
        withColumnCount<C - 1>(static_cast<int>(cols - j), [&]<int N>() {
            columns<R, N, Masked, Add>(a, lda, inner, b + j * ldb, ldb, out + j * ldo, ldo, last);
        });
}

/// Depth of one pass over a row block: 64 rows x 128 floats of A is 32 KB, which stays in
/// L1 while every column group reads it.
constexpr int kInnerBlock = 128;

template <bool Add>
void rowBlocks(const float* a, Eigen::Index lda, Eigen::Index rows, int inner, const float* b,
               Eigen::Index ldb, float* out, Eigen::Index ldo, Eigen::Index cols) {
    for (Eigen::Index top = 0; top < rows; top += 64) {
        const Eigen::Index height = std::min<Eigen::Index>(64, rows - top);
        const int vectors = static_cast<int>((height + 15) / 16);
        const int last = static_cast<int>(height - 16 * (vectors - 1)); // rows in the last
        const float* at = a + top;
        float* ot = out + top;
        auto run = [&](auto masked) {
            constexpr bool M = decltype(masked)::value;
            switch (vectors) {
            case 1: rowBlock<1, M, Add>(at, lda, inner, b, ldb, ot, ldo, cols, last); break;
            case 2: rowBlock<2, M, Add>(at, lda, inner, b, ldb, ot, ldo, cols, last); break;
            case 3: rowBlock<3, M, Add>(at, lda, inner, b, ldb, ot, ldo, cols, last); break;
            default: rowBlock<4, M, Add>(at, lda, inner, b, ldb, ot, ldo, cols, last); break;
            }
        };
        if (last == 16)
            run(std::false_type{});
        else
            run(std::true_type{});
    }
}

/// A deep product (the projections: a module's vertices deep) goes in passes of
/// kInnerBlock: every column group of a pass then reads A's rows from L1 rather than L2.
template <bool Add>
void product(const float* a, Eigen::Index lda, Eigen::Index rows, int inner, const float* b,
             Eigen::Index ldb, float* out, Eigen::Index ldo, Eigen::Index cols) {
    if (inner <= kInnerBlock + kInnerBlock / 2) {
        rowBlocks<Add>(a, lda, rows, inner, b, ldb, out, ldo, cols);
        return;
    }
    for (int top = 0; top < inner; top += kInnerBlock) {
        const int depth = std::min(kInnerBlock, inner - top);
        if (top == 0)
            rowBlocks<Add>(a, lda, rows, depth, b, ldb, out, ldo, cols);
        else
            rowBlocks<true>(a + top * lda, lda, rows, depth, b + top, ldb, out, ldo, cols);
    }
}

template <bool Add, typename A, typename B, typename Out>
void dispatch(const A& a, const B& b, Out& out) {
    MRT_CHECK(a.cols() == b.rows() && out.rows() == a.rows() && out.cols() == b.cols(),
              "%ld x %ld times %ld x %ld into %ld x %ld", long(a.rows()), long(a.cols()),
              long(b.rows()), long(b.cols()), long(out.rows()), long(out.cols()));
    MRT_CHECK(a.innerStride() == 1 && b.innerStride() == 1 && out.innerStride() == 1,
              "column-major blocks only");
    if (out.size() == 0)
        return;
    if (a.cols() == 0) { // no depth: a's data may be null, and nothing is summed
        if (!Add)
            out.setZero();
        return;
    }
    product<Add>(a.data(), a.outerStride(), a.rows(), static_cast<int>(a.cols()), b.data(),
                 b.outerStride(), out.data(), out.outerStride(), b.cols());
}

/// out += a b (out must not overlap a or b).
template <typename A, typename B, typename Out>
void addProduct(const A& a, const B& b, Out&& out) {
    dispatch<true>(a, b, out);
}

/// out = a b (out must not overlap a or b).
template <typename A, typename B, typename Out>
void setProduct(const A& a, const B& b, Out&& out) {
    dispatch<false>(a, b, out);
}

} // namespace mrt::small_product
