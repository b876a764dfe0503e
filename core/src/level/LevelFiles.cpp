#include "mrt/level/LevelFiles.h"

#include "mrt/level/LevelIO.h"
#include "mrt/util/AtomicFile.h"

#include <filesystem>

namespace mrt {

std::string backupPath(const std::string& levelPath) {
    return levelPath + ".bak";
}

std::string autosavePath(const std::string& levelPath) {
    return levelPath + ".autosave";
}

Status saveLevelWithBackup(const Level& level, const std::string& path) {
    std::error_code ec;
    if (std::filesystem::exists(path, ec)) {
        Result<std::string> previous = readFile(path);
        if (!previous)
            return Error{"cannot keep a backup of " + path + ": " + previous.error()};
        if (Status s = writeFileAtomically(backupPath(path), *previous); !s)
            return s;
    }
    return saveLevel(level, path);
}

Status writeAutosave(const Level& level, const std::string& levelPath) {
    return saveLevel(level, autosavePath(levelPath));
}

Result<std::optional<Level>> findRecovery(const std::string& levelPath) {
    const std::string path = autosavePath(levelPath);
    std::error_code ec;
    if (!std::filesystem::exists(path, ec))
        return std::optional<Level>();
    Result<Level> autosaved = loadLevel(path);
    if (!autosaved)
        return Error{"the autosave cannot be read: " + autosaved.error()};
    // Nothing to recover when the saved file already holds the same level.
    if (std::filesystem::exists(levelPath, ec))
        if (Result<Level> saved = loadLevel(levelPath); saved && *saved == *autosaved)
            return std::optional<Level>();
    return std::optional<Level>(std::move(*autosaved));
}

Status discardAutosave(const std::string& levelPath) {
    const std::string path = autosavePath(levelPath);
    std::error_code ec;
    std::filesystem::remove(path, ec);
    if (ec)
        return Error{"cannot remove " + path + ": " + ec.message()};
    return {};
}

} // namespace mrt
