// libFuzzer target: the level loader. Any bytes must give a level or an error message, never
// a crash, a hang or a sanitizer report; an accepted level must save and load back equal,
// and must fit the limits (so building its grid cannot run out of memory).
#include "mrt/geometry/LevelGrid.h"
#include "mrt/level/LevelIO.h"
#include "mrt/level/LevelWarnings.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    mrt::Result<mrt::Level> level = mrt::parseLevel(text, "fuzz.json");
    if (!level) {
        // An error is one line that names the file.
        const std::string& e = level.error();
        if (!e.starts_with("fuzz.json: ") || e.find('\n') != std::string::npos) {
            std::fprintf(stderr, "bad error message: %s\n", e.c_str());
            std::abort();
        }
        return 0;
    }
    // Save and load back: the same level, bit for bit.
    const std::string saved = mrt::levelToJson(*level).dump();
    mrt::Result<mrt::Level> again = mrt::parseLevel(saved, "saved.json");
    if (!again || !(*again == *level)) {
        std::fprintf(stderr, "round trip failed: %s\n",
                     again ? mrt::levelDifference(*level, *again).c_str() : again.error().c_str());
        std::abort();
    }
    // What an accepted level may cost is bounded: the grid and the warnings are cheap.
    const mrt::LevelGrid grid(*level);
    if (grid.width() > mrt::kMaxGridSide || grid.depth() > mrt::kMaxGridSide)
        std::abort();
    (void)mrt::levelWarnings(*level);
    return 0;
}
