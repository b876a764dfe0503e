#pragma once
// An operator packed for products in bfloat16 (core/src/runtime/Bf16Product.h does them):
// per vector of 16 rows and per pair of inner indices (2p, 2p + 1), 32 bfloat16 with row
// r's pair at 2r and 2r + 1, the operand layout of AVX512-BF16's vdpbf16ps. Rows are padded
// to a multiple of 16 and the inner dimension to an even count, with zeros.

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace mrt {

struct Bf16Operator {
    int rows = 0, inner = 0;
    int vectors = 0, pairs = 0;      ///< 16-row vectors, inner pairs
    std::vector<std::uint16_t> data; ///< vectors x pairs x 32
    /// The same values in float, for a build without AVX512-BF16 (empty with it).
    Eigen::MatrixXf rounded;
    bool empty() const { return rows == 0; }
};

} // namespace mrt
