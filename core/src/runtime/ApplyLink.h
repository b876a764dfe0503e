#pragma once
// MrtSolver::applyLink, inline: both the bounce loop and the local update call it once per
// link and channel in their innermost loops, where a call costs as much as the product.

#include "mrt/runtime/MrtSolver.h"
#include "mrt/util/Check.h"

namespace mrt {

[[gnu::always_inline]] inline void MrtSolver::applyLink(const Link& l, const float* from, float* to,
                                                      float* also) const {
    const int f = m_fieldSize;
    if (l.through < 0) {
        for (int r = 0; r < f; ++r)
            to[r] += from[r];
        if (also)
            for (int r = 0; r < f; ++r)
                also[r] += from[r];
        return;
    }
    float field[64];
    if (f == 16) { // the default field size: a fixed-size, unrolled product (lazyProduct: no
                   // call into the general GEMV kernel)
        Eigen::Map<Eigen::Matrix<float, 16, 1>>(field).noalias() =
            Eigen::Map<const Eigen::Matrix<float, 16, 16>>(m_composed[l.through].data())
                .lazyProduct(Eigen::Map<const Eigen::Matrix<float, 16, 1>>(from));
    } else {
        MRT_CHECK(f <= 64, "field size %d", f);
        Eigen::Map<Eigen::VectorXf>(field, f).noalias() =
            m_composed[l.through] * Eigen::Map<const Eigen::VectorXf>(from, f);
    }
    for (int r = 0; r < f; ++r)
        to[r] += field[r];
    if (also)
        for (int r = 0; r < f; ++r)
            also[r] += field[r];
}

} // namespace mrt
