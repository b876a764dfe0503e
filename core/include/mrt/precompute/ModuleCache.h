#pragma once

#include "mrt/precompute/ModulePrecompute.h"
#include "mrt/util/Result.h"

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace mrt {

/// Version of the cache file layout; a file of another version is recomputed.
inline constexpr std::uint32_t kCacheFormatVersion = 1;

/// Where caches live unless told otherwise: $MRT_CACHE_DIR, else $XDG_CACHE_HOME/mrt-editor,
/// else $HOME/.cache/mrt-editor, else ./.mrt-cache.
std::string defaultCacheDirectory();

/// Write one precomputed module atomically: a 48-byte header (magic "MRTCACHE", format
/// version, transport version, key, payload size, FNV-1a checksum of the payload), then
/// the payload (variant, sizes, bases in double, little-endian).
Status writeCacheFile(const std::string& path, const PrecomputedModule& module,
                      std::uint64_t key);

/// Read a cache file and check it: magic, versions, key, size and checksum. Any mismatch is
/// an error naming the file and what was wrong; nothing half-read is returned.
Result<PrecomputedModule> readCacheFile(const std::string& path, std::uint64_t expectedKey);

/// The same for the interface operators shared by all variants.
Status writeInterfaceFile(const std::string& path, const InterfaceOperators& ops,
                          std::uint64_t key);
Result<InterfaceOperators> readInterfaceFile(const std::string& path, std::uint64_t expectedKey);

/// One-line messages from the cache (a file recomputed, a folder not writable).
using CacheLog = std::function<void(const std::string& line)>;
/// Progress of a batch: `done` of `total` steps finished.
using CacheProgress = std::function<void(int done, int total)>;

/// Precomputed modules by variant: in memory, on disk in `directory`, or computed on first
/// use and stored. A stale, truncated or corrupt file is reported in one line and recomputed.
/// Thread-safe.
class ModuleCache {
public:
    ModuleCache(std::string directory, PrecomputeSettings settings);

    const std::string& directory() const { return m_directory; }
    const PrecomputeSettings& settings() const { return m_settings; }
    /// The file of a variant: "<type>-r<resolution>-<albedo hash>.mrtc".
    std::string pathFor(const ModuleVariant& variant) const;

    /// The file of the interface operators: "interfaces-r<resolution>.mrtc".
    std::string interfacePath() const;
    /// The interface operators (light fields, Pin, Pout, Pthrough); loaded or computed once.
    std::shared_ptr<const InterfaceOperators> interfaces(const CacheLog& log = {});

    /// The precomputed variant; loads or computes it if needed (never fails: a cache that
    /// cannot be read or written only costs time, and says so through `log`).
    std::shared_ptr<const PrecomputedModule> get(const ModuleVariant& variant,
                                                 const CacheLog& log = {});
    /// Make all `variants` ready, computing missing ones in parallel.
    void prepare(const std::vector<ModuleVariant>& variants, const CacheLog& log = {},
                 const CacheProgress& progress = {});

    /// What the cache did since it was made.
    struct Stats {
        int loaded = 0;   ///< module variants read from disk
        int computed = 0; ///< module variants precomputed (missing or rejected file)
        int rejected = 0; ///< files (variants or interfaces) found stale, truncated or corrupt
        bool interfacesLoaded = false;   ///< the interface operators came from disk
        bool interfacesComputed = false; ///< the interface operators were computed
        double computeMs = 0;            ///< time spent computing, variants and interfaces
    };
    Stats stats() const;

private:
    std::shared_ptr<const PrecomputedModule> loadOrCompute(const ModuleVariant& variant,
                                                           const CacheLog& log);

    std::string m_directory;
    PrecomputeSettings m_settings;
    mutable std::mutex m_mutex;
    std::mutex m_interfaceMutex; ///< held while the interface operators load or compute
    std::shared_ptr<const InterfaceOperators> m_interfaces;
    std::map<std::uint64_t, std::shared_ptr<const PrecomputedModule>> m_modules;
    Stats m_stats;
};

} // namespace mrt
