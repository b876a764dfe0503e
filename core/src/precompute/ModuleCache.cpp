#include "mrt/precompute/ModuleCache.h"

#include "CacheIO.h"

#include "mrt/util/AtomicFile.h"
#include "mrt/util/ParallelFor.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>

namespace mrt {

using namespace cacheio;

namespace {

void putVec3(Writer& w, const Vec3& v) {
    w.put(v.x);
    w.put(v.y);
    w.put(v.z);
}

Vec3 getVec3(Reader& r) {
    const double x = r.get<double>(), y = r.get<double>(), z = r.get<double>();
    return {x, y, z};
}

std::string payloadOf(const PrecomputedModule& m) {
    Writer w;
    w.put<std::uint8_t>(static_cast<std::uint8_t>(m.variant.type));
    putVec3(w, m.variant.materials.floor);
    putVec3(w, m.variant.materials.ceiling);
    putVec3(w, m.variant.materials.wall);
    w.put<std::int32_t>(m.resolution);
    w.put<double>(m.cellSize);
    w.put<std::uint8_t>(m.grey ? 1 : 0);
    w.put<std::int32_t>(m.vertexCount);
    w.put<std::int32_t>(m.priorSamples);
    w.put<double>(m.timings.transfer);
    w.put<double>(m.timings.prior);
    w.put<double>(m.timings.bases);
    for (int c = 0; c < m.channelCount(); ++c)
        for (const ModuleBasis& b : m.bases[c]) {
            w.put<std::uint8_t>(static_cast<std::uint8_t>(b.type));
            w.put(b.directFromCoeff);
            w.put(b.indirectFromCoeff);
            w.put(b.coeffFromDirect);
            w.put(b.singularValues);
            w.put(b.area);
        }
    return std::move(w.bytes());
}

/// Parse a payload whose checksum already matched; still validates every size, so a file
/// written by a buggy build cannot crash a reader.
Result<PrecomputedModule> parsePayload(std::string_view payload, const std::string& path) {
    Reader r(payload);
    PrecomputedModule m;
    const auto type = r.get<std::uint8_t>();
    if (type >= kModuleTypeCount)
        return Error{path + ": cache payload names module type " + std::to_string(type)};
    m.variant.type = static_cast<ModuleType>(type);
    m.variant.materials.floor = getVec3(r);
    m.variant.materials.ceiling = getVec3(r);
    m.variant.materials.wall = getVec3(r);
    m.resolution = r.get<std::int32_t>();
    m.cellSize = r.get<double>();
    m.grey = r.get<std::uint8_t>() != 0;
    m.vertexCount = r.get<std::int32_t>();
    m.priorSamples = r.get<std::int32_t>();
    m.timings.transfer = r.get<double>();
    m.timings.prior = r.get<double>();
    m.timings.bases = r.get<double>();
    for (int c = 0; r.ok() && c < m.channelCount(); ++c)
        for (std::size_t b = 0; r.ok() && b < kBasisTypeCount; ++b) {
            ModuleBasis& basis = m.bases[c][b];
            basis.type = static_cast<BasisType>(r.get<std::uint8_t>());
            basis.directFromCoeff = r.matrix();
            basis.indirectFromCoeff = r.matrix();
            basis.coeffFromDirect = r.matrix();
            basis.singularValues = r.vector();
            basis.area = r.vector();
            const auto n = m.vertexCount;
            const auto k = basis.directFromCoeff.cols();
            const bool shaped =
                basis.type == kAllBasisTypes[b] && basis.directFromCoeff.rows() == n &&
                basis.indirectFromCoeff.rows() == n && basis.indirectFromCoeff.cols() == k &&
                (basis.coeffFromDirect.size() == 0 ||
                 (basis.coeffFromDirect.rows() == k && basis.coeffFromDirect.cols() == n)) &&
                basis.area.size() == n;
            if (r.ok() && !shaped)
                return Error{path + ": cache payload has inconsistent basis shapes"};
        }
    if (!r.ok() || !r.atEnd())
        return Error{path + ": cache payload is malformed"};
    return m;
}

} // namespace

std::string defaultCacheDirectory() {
    if (const char* dir = std::getenv("MRT_CACHE_DIR"); dir && *dir)
        return dir;
    if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
        return std::string(xdg) + "/mrt-editor";
    if (const char* home = std::getenv("HOME"); home && *home)
        return std::string(home) + "/.cache/mrt-editor";
    return ".mrt-cache";
}

namespace cacheio {

Status writeCachePayload(const std::string& path, const std::string& payload,
                         std::uint64_t key) {
    Writer header;
    header.bytes().append(kMagic, sizeof kMagic);
    header.put<std::uint32_t>(kCacheFormatVersion);
    header.put<std::uint32_t>(kTransportVersion);
    header.put<std::uint64_t>(key);
    header.put<std::uint64_t>(payload.size());
    header.put<std::uint64_t>(fnv1a(payload));
    header.put<std::uint64_t>(0); // reserved
    static_assert(sizeof kMagic + 2 * 4 + 4 * 8 == kHeaderBytes);
    return writeFileAtomically(path, header.bytes() + payload);
}

Result<std::string> readCachePayload(const std::string& path, std::uint64_t expectedKey) {

    auto bytes = readFile(path);
    if (!bytes)
        return Error{bytes.error()};
    const std::string& data = *bytes;
    if (data.size() < kHeaderBytes)
        return Error{path + ": truncated cache file (" + std::to_string(data.size()) +
                     " bytes, shorter than its header)"};
    if (std::memcmp(data.data(), kMagic, sizeof kMagic) != 0)
        return Error{path + ": not an mrt cache file"};
    Reader header(std::string_view(data).substr(sizeof kMagic, kHeaderBytes - sizeof kMagic));
    const auto format = header.get<std::uint32_t>();
    const auto transport = header.get<std::uint32_t>();
    const auto key = header.get<std::uint64_t>();
    const auto size = header.get<std::uint64_t>();
    const auto checksum = header.get<std::uint64_t>();
    if (format != kCacheFormatVersion)
        return Error{path + ": cache format version " + std::to_string(format) + ", expected " +
                     std::to_string(kCacheFormatVersion)};
    if (transport != kTransportVersion)
        return Error{path + ": cache from transport version " + std::to_string(transport) +
                     ", expected " + std::to_string(kTransportVersion)};
    if (key != expectedKey) {
        char message[96];
        std::snprintf(message, sizeof message, ": stale cache (key %016llx, expected %016llx)",
                      static_cast<unsigned long long>(key),
                      static_cast<unsigned long long>(expectedKey));
        return Error{path + message};
    }
    if (data.size() - kHeaderBytes != size)
        return Error{path + ": truncated cache file (" +
                     std::to_string(data.size() - kHeaderBytes) + " of " + std::to_string(size) +
                     " payload bytes)"};
    const std::string_view payload = std::string_view(data).substr(kHeaderBytes);
    if (fnv1a(payload) != checksum)
        return Error{path + ": corrupt cache file (checksum mismatch)"};
    return std::string(payload);
}

} // namespace cacheio

Status writeCacheFile(const std::string& path, const PrecomputedModule& module,
                      std::uint64_t key) {
    return writeCachePayload(path, payloadOf(module), key);
}

Result<PrecomputedModule> readCacheFile(const std::string& path, std::uint64_t expectedKey) {
    auto payload = readCachePayload(path, expectedKey);
    if (!payload)
        return Error{payload.error()};
    return parsePayload(*payload, path);
}

Status writeInterfaceFile(const std::string& path, const InterfaceOperators& ops,
                          std::uint64_t key) {
    Writer w;
    w.put<std::int32_t>(ops.settings.positions);
    w.put<std::int32_t>(ops.settings.directions);
    w.put<std::int32_t>(ops.settings.basis);
    w.put<std::int32_t>(ops.settings.raysPerBin);
    w.put(ops.fieldBasis);
    w.put(ops.fieldSingularValues);
    for (int t = 0; t < kModuleTypeCount; ++t)
        for (int side = 0; side < 4; ++side) {
            w.put(ops.fieldFromRadiosity[t][side]);
            w.put(ops.irradianceFromField[t][side]);
        }
    for (const auto& m : ops.through)
        w.put(m);
    return writeCachePayload(path, w.bytes(), key);
}

Result<InterfaceOperators> readInterfaceFile(const std::string& path, std::uint64_t expectedKey) {
    auto payload = readCachePayload(path, expectedKey);
    if (!payload)
        return Error{payload.error()};
    Reader r(*payload);
    InterfaceOperators ops;
    ops.settings.positions = r.get<std::int32_t>();
    ops.settings.directions = r.get<std::int32_t>();
    ops.settings.basis = r.get<std::int32_t>();
    ops.settings.raysPerBin = r.get<std::int32_t>();
    // Sizes from the file are checked before anything multiplies them (binCount overflows).
    const auto inRange = [](int v, int hi) { return v >= 1 && v <= hi; };
    if (!r.ok() || !inRange(ops.settings.positions, 16) || !inRange(ops.settings.directions, 16) ||
        !inRange(ops.settings.basis, 4096) || !inRange(ops.settings.raysPerBin, 64))
        return Error{path + ": cache payload has out-of-range interface settings"};
    ops.fieldBasis = r.matrix();
    ops.fieldSingularValues = r.vector();
    const Eigen::Index f = ops.fieldBasis.cols();
    bool shaped = r.ok() && ops.fieldBasis.rows() == ops.settings.binCount();
    for (int t = 0; t < kModuleTypeCount; ++t)
        for (int side = 0; side < 4; ++side) {
            ops.fieldFromRadiosity[t][side] = r.matrix();
            ops.irradianceFromField[t][side] = r.matrix();
            const auto& out = ops.fieldFromRadiosity[t][side];
            const auto& in = ops.irradianceFromField[t][side];
            const bool open = openSidesAtRotation0(static_cast<ModuleType>(t))
                                  .has(static_cast<Side>(side));
            shaped = shaped && (open ? out.rows() == f && in.cols() == f &&
                                           out.cols() == in.rows()
                                     : out.size() == 0 && in.size() == 0);
        }
    for (auto& m : ops.through) {
        m = r.matrix();
        shaped = shaped && m.rows() == f && m.cols() == f;
    }
    if (!r.ok() || !r.atEnd() || !shaped)
        return Error{path + ": cache payload is malformed"};
    return ops;
}

ModuleCache::ModuleCache(std::string directory, PrecomputeSettings settings)
    : m_directory(std::move(directory)), m_settings(settings) {}

std::string ModuleCache::pathFor(const ModuleVariant& variant) const {
    const Materials& m = variant.materials;
    char text[256];
    std::snprintf(text, sizeof text, "%a %a %a %a %a %a %a %a %a", m.floor.x, m.floor.y,
                  m.floor.z, m.ceiling.x, m.ceiling.y, m.ceiling.z, m.wall.x, m.wall.y, m.wall.z);
    char name[128];
    std::snprintf(name, sizeof name, "%s-r%d-%08x.mrtc", moduleTypeName(variant.type),
                  m_settings.resolution, static_cast<unsigned>(fnv1a(text) & 0xffffffffu));
    return m_directory + "/" + name;
}

std::string ModuleCache::interfacePath() const {
    char name[64];
    std::snprintf(name, sizeof name, "interfaces-r%d.mrtc", m_settings.resolution);
    return m_directory + "/" + name;
}

std::shared_ptr<const InterfaceOperators> ModuleCache::interfaces(const CacheLog& log) {
    std::lock_guard interfaceLock(m_interfaceMutex);
    if (m_interfaces)
        return m_interfaces;
    const std::uint64_t key = interfaceKey(m_settings);
    const std::string path = interfacePath();
    std::error_code ec;
    if (std::filesystem::exists(path, ec)) {
        auto loaded = readInterfaceFile(path, key);
        if (loaded) {
            m_interfaces = std::make_shared<const InterfaceOperators>(std::move(*loaded));
            std::lock_guard lock(m_mutex);
            m_stats.interfacesLoaded = true;
            return m_interfaces;
        }
        if (log)
            log(loaded.error() + "; recomputing");
        std::lock_guard lock(m_mutex);
        ++m_stats.rejected;
    }
    const auto start = std::chrono::steady_clock::now();
    m_interfaces = std::make_shared<const InterfaceOperators>(
        computeInterfaceOperators(m_settings.resolution, m_settings.cellSize,
                                  m_settings.interfaces, m_settings.prior.samples));
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count();
    std::filesystem::create_directories(m_directory, ec);
    if (Status s = writeInterfaceFile(path, *m_interfaces, key); !s && log)
        log(s.error() + "; the precompute is kept in memory only");
    std::lock_guard lock(m_mutex);
    m_stats.interfacesComputed = true;
    m_stats.computeMs += ms;
    return m_interfaces;
}

std::shared_ptr<const PrecomputedModule> ModuleCache::get(const ModuleVariant& variant,
                                                          const CacheLog& log) {
    const std::uint64_t key = precomputeKey(variant, m_settings);
    {
        std::lock_guard lock(m_mutex);
        if (auto it = m_modules.find(key); it != m_modules.end())
            return it->second;
    }
    auto module = loadOrCompute(variant, log);
    std::lock_guard lock(m_mutex);
    return m_modules.emplace(key, std::move(module)).first->second;
}

void ModuleCache::prepare(const std::vector<ModuleVariant>& variants, const CacheLog& log,
                          const CacheProgress& progress) {
    // Distinct variants not yet in memory.
    std::vector<ModuleVariant> todo;
    {
        std::lock_guard lock(m_mutex);
        std::set<std::uint64_t> seen;
        for (const ModuleVariant& v : variants) {
            const std::uint64_t key = precomputeKey(v, m_settings);
            if (!m_modules.count(key) && seen.insert(key).second)
                todo.push_back(v);
        }
    }
    // The interface operators first: every variant's prior includes the light they inject.
    const bool needInterfaces = !m_interfaces;
    const int total = static_cast<int>(todo.size()) + (needInterfaces ? 1 : 0);
    std::mutex progressMutex;
    int done = 0;
    if (progress)
        progress(0, total);
    interfaces(log);
    if (needInterfaces) {
        done = 1;
        if (progress)
            progress(done, total);
    }
    parallelFor(todo.size(), 1, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
            get(todo[i], log);
            std::lock_guard lock(progressMutex);
            ++done;
            if (progress)
                progress(done, total);
        }
    });
}

ModuleCache::Stats ModuleCache::stats() const {
    std::lock_guard lock(m_mutex);
    return m_stats;
}

std::shared_ptr<const PrecomputedModule> ModuleCache::loadOrCompute(const ModuleVariant& variant,
                                                                    const CacheLog& log) {
    const std::uint64_t key = precomputeKey(variant, m_settings);
    const std::string path = pathFor(variant);
    std::error_code ec;
    if (std::filesystem::exists(path, ec)) {
        auto loaded = readCacheFile(path, key);
        if (loaded && loaded->variant == variant) {
            std::lock_guard lock(m_mutex);
            ++m_stats.loaded;
            return std::make_shared<const PrecomputedModule>(std::move(*loaded));
        }
        if (log)
            log((loaded ? path + ": cache holds another variant" : loaded.error()) +
                "; recomputing");
        std::lock_guard lock(m_mutex);
        ++m_stats.rejected;
    }

    const auto ops = interfaces(log);
    const auto start = std::chrono::steady_clock::now();
    auto module =
        std::make_shared<PrecomputedModule>(precomputeModule(variant, m_settings, ops.get()));
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count();
    std::filesystem::create_directories(m_directory, ec);
    if (Status s = writeCacheFile(path, *module, key); !s && log)
        log(s.error() + "; the precompute is kept in memory only");
    std::lock_guard lock(m_mutex);
    ++m_stats.computed;
    m_stats.computeMs += ms;
    return module;
}

} // namespace mrt
