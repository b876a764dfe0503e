#pragma once
// MrtSolver::applyLink, inline: both the bounce loop and the local update call it once per
// link in their innermost loops, where a call costs as much as the product.

#include "mrt/runtime/MrtSolver.h"
#include "mrt/util/Check.h"

#include "runtime/Lanes16.h"

namespace mrt {

template <int Channels>
[[gnu::always_inline]] inline void MrtSolver::applyLink(const Link& l, const float* const* from,
                                                        float* const* to,
                                                        float* const* also) const {
    const int f = m_fieldSize;
    if (f == 16) { // the default field size
        using lanes::Lanes16;
        Lanes16 field[3];
        if (l.through < 0) {
            for (int c = 0; c < Channels; ++c)
                field[c] = lanes::load(from[c]);
        } else {
            // T x for every channel at once: each column of T is loaded once and meets all
            // channels, and four partial sums per channel keep the FMA chains short.
            const float* t = m_composed[l.through].data();
            Lanes16 sum[3][4] = {};
            for (int j = 0; j < 16; j += 4)
                for (int q = 0; q < 4; ++q) {
                    const Lanes16 column = lanes::load(t + 16 * (j + q));
                    for (int c = 0; c < Channels; ++c)
                        sum[c][q] += column * from[c][j + q];
                }
            for (int c = 0; c < Channels; ++c)
                field[c] = (sum[c][0] + sum[c][1]) + (sum[c][2] + sum[c][3]);
        }
        for (int c = 0; c < Channels; ++c) {
            lanes::addTo(to[c], field[c]);
            if (also)
                lanes::addTo(also[c], field[c]);
        }
        return;
    }
    MRT_CHECK(f <= 64, "field size %d", f);
    for (int c = 0; c < Channels; ++c) {
        float field[64];
        Eigen::Map<Eigen::VectorXf> out(field, f);
        const Eigen::Map<const Eigen::VectorXf> in(from[c], f);
        if (l.through < 0)
            out = in;
        else
            out.noalias() = m_composed[l.through] * in;
        Eigen::Map<Eigen::VectorXf>(to[c], f) += out;
        if (also)
            Eigen::Map<Eigen::VectorXf>(also[c], f) += out;
    }
}

} // namespace mrt
