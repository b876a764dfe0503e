// libFuzzer target: the script loader. Any bytes must give a script or one error message,
// never a crash, an escaping exception, a hang or a sanitizer report.
#include "mrt/level/Script.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    mrt::Result<mrt::Script> script = mrt::parseScript(text, "/fuzz/script.json");
    if (!script) {
        const std::string& e = script.error();
        if (!e.starts_with("/fuzz/script.json: ") || e.find('\n') != std::string::npos) {
            std::fprintf(stderr, "bad error message: %s\n", e.c_str());
            std::abort();
        }
    }
    return 0;
}
