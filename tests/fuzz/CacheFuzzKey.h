#pragma once

#include <cstdint>

namespace mrt::fuzz {

/// The key the cache fuzz target expects and its seeds are written with (any fixed value).
inline constexpr std::uint64_t kCacheFuzzKey = 0x6d72742d66757a7aull;

} // namespace mrt::fuzz
