#pragma once

#include <array>
#include <cstdint>

namespace mrt {

/// A cell side. North = -Z, East = +X, South = +Z, West = -X (clockwise seen from above).
enum class Side : std::uint8_t { North = 0, East = 1, South = 2, West = 3 };

inline constexpr std::array<Side, 4> kAllSides = {Side::North, Side::East, Side::South,
                                                  Side::West};

/// The side reached by turning `side` clockwise (seen from above) by `rotationDeg` (0/90/180/270).
constexpr Side rotateSide(Side side, int rotationDeg) {
    return static_cast<Side>((static_cast<int>(side) + rotationDeg / 90) % 4);
}

/// The side facing `side` across the shared face of two neighbouring cells.
constexpr Side oppositeSide(Side side) { return rotateSide(side, 180); }

/// Grid step (dx, dz) from a cell to its neighbour across `side`.
constexpr std::array<int, 2> sideStep(Side side) {
    switch (side) {
    case Side::North: return {0, -1};
    case Side::East: return {1, 0};
    case Side::South: return {0, 1};
    case Side::West: return {-1, 0};
    }
    return {0, 0};
}

/// Lower-case name used in files and messages ("north").
const char* sideName(Side side);

/// A set of sides as a 4-bit mask (bit i = Side i).
struct SideSet {
    std::uint8_t bits = 0;

    constexpr bool has(Side s) const { return (bits >> static_cast<int>(s)) & 1u; }
    constexpr void add(Side s) { bits |= static_cast<std::uint8_t>(1u << static_cast<int>(s)); }
    constexpr int count() const {
        return (bits & 1) + ((bits >> 1) & 1) + ((bits >> 2) & 1) + ((bits >> 3) & 1);
    }
    /// The same set after rotating the cell clockwise by `rotationDeg`.
    constexpr SideSet rotated(int rotationDeg) const {
        SideSet out;
        for (Side s : kAllSides)
            if (has(s))
                out.add(rotateSide(s, rotationDeg));
        return out;
    }
    constexpr bool operator==(const SideSet& o) const { return bits == o.bits; }
};

} // namespace mrt
