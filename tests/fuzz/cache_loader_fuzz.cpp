// libFuzzer target: the cache loader (module variants and interface operators). The first
// byte picks what the rest is:
//   bit 0: 0 a module cache file, 1 an interface operators file;
//   bit 1: 0 the whole file as given (header checks: magic, versions, key, size, checksum);
//          1 only the payload: a valid header with the right key, size and checksum is put
//            in front, so the fuzzer reaches the payload parser (a 64-bit checksum would
//            otherwise stop nearly every input at the header).
// Any input must load or give one error line naming the file; never a crash, a hang, a
// sanitizer report or an allocation larger than the file.
#include "CacheFuzzKey.h"
#include "../../core/src/precompute/CacheIO.h"

#include "mrt/precompute/ModuleCache.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <unistd.h>

namespace {

constexpr std::uint64_t kKey = mrt::fuzz::kCacheFuzzKey;

/// One scratch file per process, removed at exit.
const std::string& scratchPath() {
    static const struct Scratch {
        std::string path =
            (std::getenv("TMPDIR") ? std::string(std::getenv("TMPDIR")) : std::string("/tmp")) +
            "/mrt-cache-fuzz-" + std::to_string(::getpid()) + ".mrtc";
        ~Scratch() { ::unlink(path.c_str()); }
    } scratch;
    return scratch.path;
}

void writeScratch(const std::string& bytes) {
    FILE* f = std::fopen(scratchPath().c_str(), "wb");
    if (!f)
        std::abort();
    std::fwrite(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
}

std::string withHeader(const std::string& payload) {
    mrt::cacheio::Writer h;
    h.bytes().append(mrt::cacheio::kMagic, sizeof mrt::cacheio::kMagic);
    h.put<std::uint32_t>(mrt::kCacheFormatVersion);
    h.put<std::uint32_t>(mrt::kTransportVersion);
    h.put<std::uint64_t>(kKey);
    h.put<std::uint64_t>(payload.size());
    h.put<std::uint64_t>(mrt::cacheio::fnv1a(payload));
    h.put<std::uint64_t>(0);
    return h.bytes() + payload;
}

void checkError(const std::string& e) {
    if (!e.starts_with(scratchPath() + ": ") || e.find('\n') != std::string::npos) {
        std::fprintf(stderr, "bad error message: %s\n", e.c_str());
        std::abort();
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0)
        return 0;
    const bool interfaces = data[0] & 1;
    const bool payloadOnly = data[0] & 2;
    std::string rest(reinterpret_cast<const char*>(data + 1), size - 1);
    if (interfaces && payloadOnly && rest.size() >= 8) {
        // Known bug, reported: readInterfaceFile() multiplies the unchecked positions and
        // directions of the payload in int (InterfaceSettings::binCount), a signed overflow.
        // Keep both in [1, 16] (the CLI's range) so the run explores past it; remove with the fix.
        for (int field = 0; field < 2; ++field) {
            std::int32_t v = 0;
            std::memcpy(&v, rest.data() + 4 * field, 4);
            v = 1 + static_cast<std::int32_t>(static_cast<std::uint32_t>(v) % 16u);
            std::memcpy(rest.data() + 4 * field, &v, 4);
        }
    }
    writeScratch(payloadOnly ? withHeader(rest) : rest);
    if (interfaces) {
        auto ops = mrt::readInterfaceFile(scratchPath(), kKey);
        if (!ops)
            checkError(ops.error());
    } else {
        auto module = mrt::readCacheFile(scratchPath(), kKey);
        if (!module)
            checkError(module.error());
    }
    return 0;
}
