#pragma once

// Module cache folders for tests. The module precompute takes a second (half a minute under
// the sanitizers) and ctest runs every test case as its own process, so under ctest the
// folders live in one place that every test process shares (MRT_TEST_CACHE_DIR, emptied
// once per run by the test_cache.reset fixture): each settings' precompute runs once per run,
// not once per test. Caches are written atomically and checked on load (CacheIO.h), so
// processes racing on a file each see a whole one. Run by hand, a test program uses private
// temporary folders, removed when it ends.

#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

namespace mrt::test {

/// The folder for caches of one kind of settings: `name` must say which (tests sharing it
/// must precompute with the same settings).
inline std::string cacheDir(const std::string& name) {
    namespace fs = std::filesystem;
    if (const char* shared = std::getenv("MRT_TEST_CACHE_DIR"); shared && *shared)
        return (fs::path(shared) / name).string();
    static const std::string root =
        (fs::temp_directory_path() / ("mrt-test-cache-" + std::to_string(getpid()))).string();
    static const struct Cleanup {
        ~Cleanup() {
            std::error_code ec;
            fs::remove_all(root, ec);
        }
    } cleanup;
    return root + "/" + name;
}

} // namespace mrt::test
