#pragma once
// Sixteen floats as one value: a field of the default size, one AVX-512 register (two AVX2
// ones elsewhere). GCC's vector extension, so that the bounce loop's kernels (ApplyLink.h,
// SmallProduct.h) build for any target.

#include <bit>
#include <cstddef>
#include <cstring>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace mrt::lanes {

typedef float Lanes16 __attribute__((vector_size(64)));

inline Lanes16 load(const float* p) {
    Lanes16 v;
    std::memcpy(&v, p, sizeof v); // an unaligned load
    return v;
}

inline void store(float* p, Lanes16 v) {
    std::memcpy(p, &v, sizeof v);
}

inline void addTo(float* p, Lanes16 v) {
    store(p, load(p) + v);
}

/// The lanes' sum, in double, always in the same order.
inline double sum(Lanes16 v) {
    double total = 0;
    for (int i = 0; i < 16; ++i)
        total += v[i];
    return total;
}

/// The first n (1 to 16) floats at p, the other lanes zero; nothing past them is read.
inline Lanes16 loadFirst(const float* p, int n) {
#if defined(__AVX512F__)
    return std::bit_cast<Lanes16>(_mm512_maskz_loadu_ps(static_cast<__mmask16>((1u << n) - 1), p));
#else
    Lanes16 v{};
    std::memcpy(&v, p, sizeof(float) * static_cast<std::size_t>(n));
    return v;
#endif
}

/// Store the first n (1 to 16) lanes of v at p; nothing past them is written.
inline void storeFirst(float* p, Lanes16 v, int n) {
#if defined(__AVX512F__)
    _mm512_mask_storeu_ps(p, static_cast<__mmask16>((1u << n) - 1), std::bit_cast<__m512>(v));
#else
    std::memcpy(p, &v, sizeof(float) * static_cast<std::size_t>(n));
#endif
}

} // namespace mrt::lanes
