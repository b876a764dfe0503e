#pragma once
// Sixteen floats as one value: a field of the default size, one AVX-512 register (two AVX2
// ones elsewhere). GCC's vector extension, so that the bounce loop's kernels (ApplyLink.h,
// SmallProduct.h) build for any target.

#include <cstring>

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

} // namespace mrt::lanes
