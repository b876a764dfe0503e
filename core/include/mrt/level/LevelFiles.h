#pragma once

#include "mrt/level/Level.h"
#include "mrt/util/Result.h"

#include <optional>
#include <string>

namespace mrt {

/// Path of the backup kept beside a level file: "<path>.bak".
std::string backupPath(const std::string& levelPath);

/// Path of a level file's autosave: "<path>.autosave" (not *.json, so globs of levels skip it).
std::string autosavePath(const std::string& levelPath);

/// Save a level atomically, first keeping the file it replaces as "<path>.bak" (also written
/// atomically; an earlier backup is replaced). The first save of a new file makes no backup.
Status saveLevelWithBackup(const Level& level, const std::string& path);

/// Write the autosave of a level being edited (atomically, as a normal level file). `levelPath`
/// is the file the level will be saved to; the editor calls this every so often while dirty().
Status writeAutosave(const Level& level, const std::string& levelPath);

/// The autosaved level of `levelPath`, when an autosave exists and differs from the level
/// file (an earlier session ended without saving): the editor offers to recover it. Empty
/// when there is nothing to recover; an error when the autosave cannot be read.
Result<std::optional<Level>> findRecovery(const std::string& levelPath);

/// Remove the autosave of `levelPath` (after a save, or when the user declines recovery).
/// Removing one that does not exist is not an error.
Status discardAutosave(const std::string& levelPath);

} // namespace mrt
