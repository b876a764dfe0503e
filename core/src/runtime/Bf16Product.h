#pragma once
// out = A B with A and B rounded to bfloat16 and the sums in float: the reconstruction's and
// the projection's product when MrtSettings::reconstruct or ::project is BFloat16. With
// AVX512-BF16 one vdpbf16ps does 32 multiply-adds (two per float lane) where an FMA does 16,
// and A takes half the bytes; bfloat16 keeps 8 bits of significand, so each factor is off by
// at most 2^-8 of itself (the bench's "Vertex products in bfloat16" table gives what that
// does to the answer).
//
// A is packed once, at solver construction (Bf16Operator.h has the layout). B is rounded
// per product: a column's consecutive values are its pairs.
// Without AVX512-BF16 the same rounded values are multiplied in float (SmallProduct).

#include <Eigen/Core>

#include <bit>
#include <cstdint>
#include <cstring>
#include <vector>

#include "mrt/runtime/Bf16Operator.h"
#include "mrt/util/Check.h"
#include "runtime/SmallProduct.h"

#if defined(__AVX512BF16__) && defined(__AVX512F__)
#include <immintrin.h>
#define MRT_HAVE_BF16_DOT 1
#else
#define MRT_HAVE_BF16_DOT 0
#endif

namespace mrt::bf16 {

/// float -> bfloat16, rounded to nearest even (what vcvtneps2bf16 does for finite values).
inline std::uint16_t fromFloat(float x) {
    std::uint32_t u;
    std::memcpy(&u, &x, sizeof u);
    u += 0x7fffu + ((u >> 16) & 1u);
    return static_cast<std::uint16_t>(u >> 16);
}

inline float toFloat(std::uint16_t b) {
    const std::uint32_t u = static_cast<std::uint32_t>(b) << 16;
    float x;
    std::memcpy(&x, &u, sizeof x);
    return x;
}

using PackedMatrix = Bf16Operator;

inline PackedMatrix pack(const Eigen::MatrixXf& a) {
    PackedMatrix p;
    p.rows = static_cast<int>(a.rows());
    p.inner = static_cast<int>(a.cols());
    p.vectors = (p.rows + 15) / 16;
    p.pairs = (p.inner + 1) / 2;
    p.data.assign(static_cast<std::size_t>(p.vectors) * p.pairs * 32, 0);
#if !MRT_HAVE_BF16_DOT
    p.rounded = a.unaryExpr([](float x) { return toFloat(fromFloat(x)); });
#endif
    for (int v = 0; v < p.vectors; ++v)
        for (int q = 0; q < p.pairs; ++q)
            for (int r = 0; r < 16 && 16 * v + r < p.rows; ++r)
                for (int j = 0; j < 2 && 2 * q + j < p.inner; ++j)
                    p.data[(static_cast<std::size_t>(v) * p.pairs + q) * 32 + 2 * r + j] =
                        fromFloat(a(16 * v + r, 2 * q + j));
    return p;
}

#if MRT_HAVE_BF16_DOT
namespace detail {

/// C columns of one row block (R vectors from `a`, the last holding `last` rows when
/// Masked): out = A B (+= when Add), B as packed pairs (ldb pairs apart per column).
template <int R, int C, bool Masked, bool Add>
[[gnu::always_inline]] inline void columns(const std::uint16_t* a, int pairs,
                                           const std::uint32_t* b, Eigen::Index ldb, float* out,
                                           Eigen::Index ldo, int last) {
    const auto mask = static_cast<__mmask16>((1u << last) - 1);
    __m512 acc[C][R];
    #pragma GCC unroll 8
    for (int c = 0; c < C; ++c)
        #pragma GCC unroll 8
        for (int r = 0; r < R; ++r) {
            const float* p = out + c * ldo + 16 * r;
            acc[c][r] = !Add                      ? _mm512_setzero_ps()
                        : Masked && r == R - 1 ? _mm512_maskz_loadu_ps(mask, p)
                                               : _mm512_loadu_ps(p);
        }
    for (int q = 0; q < pairs; ++q) {
        __m512i column[R];
        #pragma GCC unroll 8
        for (int r = 0; r < R; ++r)
            column[r] = _mm512_loadu_si512(a + (static_cast<std::size_t>(r) * pairs + q) * 32);
        #pragma GCC unroll 8
        for (int c = 0; c < C; ++c) {
            const __m512i x = _mm512_set1_epi32(static_cast<int>(b[c * ldb + q]));
            #pragma GCC unroll 8
            for (int r = 0; r < R; ++r)
                acc[c][r] = _mm512_dpbf16_ps(acc[c][r], std::bit_cast<__m512bh>(column[r]),
                                             std::bit_cast<__m512bh>(x));
        }
    }
    #pragma GCC unroll 8
    for (int c = 0; c < C; ++c)
        #pragma GCC unroll 8
        for (int r = 0; r < R; ++r) {
            float* p = out + c * ldo + 16 * r;
            if (Masked && r == R - 1)
                _mm512_mask_storeu_ps(p, mask, acc[c][r]);
            else
                _mm512_storeu_ps(p, acc[c][r]);
        }
}

template <int R, bool Masked, bool Add>
void rowBlock(const std::uint16_t* a, int pairs, const std::uint32_t* b, Eigen::Index ldb,
              float* out, Eigen::Index ldo, Eigen::Index cols, int last) {
    constexpr int C = R == 1 ? 8 : R == 2 ? 6 : 4; // as in SmallProduct: 12-16 accumulators
    Eigen::Index j = 0;
    for (; j + C <= cols; j += C)
        columns<R, C, Masked, Add>(a, pairs, b + j * ldb, ldb, out + j * ldo, ldo, last);
    if (j < cols)
        small_product::withColumnCount<C - 1>(static_cast<int>(cols - j), [&]<int N>() {
            columns<R, N, Masked, Add>(a, pairs, b + j * ldb, ldb, out + j * ldo, ldo, last);
        });
}

} // namespace detail
#endif

/// out = A B (+= when Add), A packed, B (A.inner x cols) and out (A.rows x cols) column
/// blocks with unit inner stride; out must not overlap B.
template <bool Add, typename B, typename Out>
void product(const PackedMatrix& a, const B& b, Out&& out) {
    MRT_CHECK(b.rows() == a.inner && out.rows() == a.rows && out.cols() == b.cols(),
              "%d x %d (packed) times %ld x %ld into %ld x %ld", a.rows, a.inner, long(b.rows()),
              long(b.cols()), long(out.rows()), long(out.cols()));
    MRT_CHECK(b.innerStride() == 1 && out.innerStride() == 1, "column-major blocks only");
    const Eigen::Index cols = b.cols();
    if (out.size() == 0)
        return;
#if MRT_HAVE_BF16_DOT
    // B's columns rounded, as pairs; per thread, reused across products.
    thread_local std::vector<std::uint32_t> pairsOfB;
    const Eigen::Index ldb = a.pairs;
    pairsOfB.resize(static_cast<std::size_t>(ldb * cols));
    for (Eigen::Index c = 0; c < cols; ++c) {
        const float* from = b.data() + c * b.outerStride();
        auto* to = reinterpret_cast<std::uint16_t*>(pairsOfB.data() + c * ldb);
        int i = 0;
        for (; i + 16 <= a.inner; i += 16)
            _mm256_storeu_si256(
                reinterpret_cast<__m256i*>(to + i),
                std::bit_cast<__m256i>(_mm512_cvtneps_pbh(_mm512_loadu_ps(from + i))));
        for (; i < a.inner; ++i)
            to[i] = fromFloat(from[i]);
        if (a.inner % 2 != 0)
            to[a.inner] = 0; // the last pair's second half meets A's zero padding
    }
    float* o = out.data();
    const Eigen::Index ldo = out.outerStride();
    for (int top = 0; top < a.vectors; top += 4) {
        const int vectors = std::min(4, a.vectors - top);
        const int last = std::min(16, a.rows - 16 * (top + vectors - 1)); // rows in the last
        const std::uint16_t* at = a.data.data() + static_cast<std::size_t>(top) * a.pairs * 32;
        float* ot = o + 16 * top;
        const std::uint32_t* bp = pairsOfB.data();
        auto run = [&](auto masked) {
            constexpr bool M = decltype(masked)::value;
            switch (vectors) {
            case 1: detail::rowBlock<1, M, Add>(at, a.pairs, bp, ldb, ot, ldo, cols, last); break;
            case 2: detail::rowBlock<2, M, Add>(at, a.pairs, bp, ldb, ot, ldo, cols, last); break;
            case 3: detail::rowBlock<3, M, Add>(at, a.pairs, bp, ldb, ot, ldo, cols, last); break;
            default: detail::rowBlock<4, M, Add>(at, a.pairs, bp, ldb, ot, ldo, cols, last); break;
            }
        };
        if (last == 16)
            run(std::false_type{});
        else
            run(std::true_type{});
    }
#else
    thread_local Eigen::MatrixXf rounded;
    rounded = b.unaryExpr([](float x) { return toFloat(fromFloat(x)); });
    if constexpr (Add)
        small_product::addProduct(a.rounded, rounded, out);
    else
        small_product::setProduct(a.rounded, rounded, out);
#endif
}

/// out = A B, in bfloat16 (see product).
template <typename B, typename Out>
void setProduct(const PackedMatrix& a, const B& b, Out&& out) {
    product<false>(a, b, out);
}

/// out += A B, in bfloat16 (see product).
template <typename B, typename Out>
void addProduct(const PackedMatrix& a, const B& b, Out&& out) {
    product<true>(a, b, out);
}

} // namespace mrt::bf16
