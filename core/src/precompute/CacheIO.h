#pragma once

// Binary cache files: a checked header and a little-endian payload. Private to core: the module
// cache, the interface operators and the probe operators write through it.

#include "mrt/util/Result.h"

#include <Eigen/Core>

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>

namespace mrt::cacheio {

constexpr char kMagic[8] = {'M', 'R', 'T', 'C', 'A', 'C', 'H', 'E'};
constexpr std::size_t kHeaderBytes = 48;
/// Largest matrix side a cache file may claim (resolution 64 gives 5 * 65^2 vertices).
constexpr std::int64_t kMaxSide = 1 << 20;

inline std::uint64_t fnv1a(std::string_view bytes) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (unsigned char c : bytes) {
        h ^= c;
        h *= 0x100000001b3ull;
    }
    return h;
}

/// Appends little-endian values (this code only runs on little-endian x86-64 and ARM).
class Writer {
public:
    template <typename T> void put(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        m_bytes.append(reinterpret_cast<const char*>(&v), sizeof v);
    }
    void put(const Eigen::MatrixXd& m) {
        put<std::int64_t>(m.rows());
        put<std::int64_t>(m.cols());
        m_bytes.append(reinterpret_cast<const char*>(m.data()),
                       static_cast<std::size_t>(m.size()) * sizeof(double));
    }
    void put(const Eigen::VectorXd& v) {
        put<std::int64_t>(v.size());
        m_bytes.append(reinterpret_cast<const char*>(v.data()),
                       static_cast<std::size_t>(v.size()) * sizeof(double));
    }
    std::string& bytes() { return m_bytes; }

private:
    std::string m_bytes;
};

/// Reads what Writer wrote; every read is bounds-checked and a failure sticks.
class Reader {
public:
    explicit Reader(std::string_view bytes) : m_bytes(bytes) {}
    bool ok() const { return m_ok; }
    bool atEnd() const { return m_pos == m_bytes.size(); }
    template <typename T> T get() {
        T v{};
        if (!take(&v, sizeof v))
            m_ok = false;
        return v;
    }
    Eigen::MatrixXd matrix() {
        const auto rows = get<std::int64_t>(), cols = get<std::int64_t>();
        if (!m_ok || rows < 0 || cols < 0 || rows > kMaxSide || cols > kMaxSide ||
            static_cast<std::uint64_t>(rows * cols) * sizeof(double) > remaining()) {
            m_ok = false;
            return {};
        }
        Eigen::MatrixXd m(rows, cols);
        take(m.data(), static_cast<std::size_t>(m.size()) * sizeof(double));
        return m;
    }
    Eigen::VectorXd vector() {
        const auto size = get<std::int64_t>();
        if (!m_ok || size < 0 || size > kMaxSide ||
            static_cast<std::uint64_t>(size) * sizeof(double) > remaining()) {
            m_ok = false;
            return {};
        }
        Eigen::VectorXd v(size);
        take(v.data(), static_cast<std::size_t>(size) * sizeof(double));
        return v;
    }

private:
    std::size_t remaining() const { return m_bytes.size() - m_pos; }
    bool take(void* out, std::size_t n) {
        if (!m_ok || n > remaining())
            return false;
        if (n == 0)
            return true; // an empty matrix has no storage: memcpy(nullptr, ..., 0) is UB
        std::memcpy(out, m_bytes.data() + m_pos, n);
        m_pos += n;
        return true;
    }
    std::string_view m_bytes;
    std::size_t m_pos = 0;
    bool m_ok = true;
};

/// Write header + payload atomically. The header (48 bytes): magic "MRTCACHE", cache format
/// version, transport version, key, payload size, FNV-1a checksum of the payload, reserved.
Status writeCachePayload(const std::string& path, const std::string& payload, std::uint64_t key);

/// The payload of a cache file after checking magic, versions, key, size and checksum; the
/// error names the file and what was wrong.
Result<std::string> readCachePayload(const std::string& path, std::uint64_t expectedKey);

} // namespace mrt::cacheio
