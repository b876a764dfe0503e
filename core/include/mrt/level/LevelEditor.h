#pragma once

#include "mrt/level/Command.h"
#include "mrt/level/LevelEdit.h"
#include "mrt/util/Result.h"

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace mrt {

/// Owns a level and its edit history. The GUI and the script runner change the level only
/// through apply(); every applied command can be undone and redone without limit. A drag or a
/// paint stroke is one history entry: call beginGroup() on mouse-down and endGroup() on
/// mouse-up, and apply() any number of commands between.
class LevelEditor {
public:
    explicit LevelEditor(Level level = {});

    /// The level as edited so far.
    const Level& level() const { return m_level; }

    /// Apply a command. On success it becomes the newest undo step (or joins the open group)
    /// and the redo steps are dropped; a command that changes nothing records nothing. On an
    /// error the level and the history stay as they were.
    Status apply(const Command& command);

    bool canUndo() const { return !m_undo.empty() || m_group.has_value(); }
    bool canRedo() const { return !m_redo.empty() && !m_group.has_value(); }
    /// Undo the newest step (closing an open group first); false when there is none.
    bool undo();
    /// Redo the step undone last; false when there is none.
    bool redo();
    /// Name of the step undo() would undo ("Place corner"), empty when none.
    std::string undoName() const;
    /// Name of the step redo() would redo, empty when none.
    std::string redoName() const;
    /// Steps that can be undone / redone.
    std::size_t undoCount() const { return m_undo.size() + (m_group ? 1 : 0); }
    std::size_t redoCount() const { return m_redo.size(); }

    /// Start a group: commands applied until the matching endGroup() form one undo step,
    /// named `name`, or after the first command when `name` is empty. Groups nest; only the
    /// outermost one counts.
    void beginGroup(std::string name = {});
    /// Close the group opened by the matching beginGroup().
    void endGroup();
    /// Undo what the open group did and close it without recording a step (Escape mid-drag).
    void cancelGroup();
    bool inGroup() const { return m_group.has_value(); }

    /// True when the level differs from the one last marked clean (saved or loaded).
    bool dirty() const;
    /// The level is now saved: dirty() turns false until the next change, undo or redo.
    void markClean();

    /// Counts every change of the level (apply, undo, redo, setLevel). The runtime keeps the
    /// count it last saw and asks changesSince() what to update.
    std::uint64_t editCount() const { return m_editCount; }
    /// What changed since editCount() was `count`: the union of the changes since. Empty
    /// (nullopt) when that is not known any more (a new level was set, or the count is older
    /// than the last kChangeLogSize changes): then update everything.
    std::optional<ChangeSummary> changesSince(std::uint64_t count) const;

    /// Start over from `level` (a file was loaded): clears the history, marks it clean.
    void setLevel(Level level);

    /// How many changes changesSince() can look back over.
    static constexpr std::size_t kChangeLogSize = 1024;

private:
    struct Step {
        std::string name;
        LevelEdit edit;
    };
    struct Group {
        std::string name;
        LevelEdit edit;
        int depth = 1;
        bool named = false;
    };

    void logChange(ChangeSummary summary);
    void closeGroup();

    Level m_level;
    std::vector<Step> m_undo;
    std::vector<Step> m_redo;
    std::optional<Group> m_group;
    /// Undo-stack size at which the level was last clean; empty when that state is gone
    /// (it was undone past and then replaced by a new step).
    std::optional<std::size_t> m_cleanDepth = 0;
    std::uint64_t m_editCount = 0;
    std::uint64_t m_resetCount = 0; ///< editCount() at the last setLevel()
    std::deque<std::pair<std::uint64_t, ChangeSummary>> m_log; ///< (count after, what changed)
};

} // namespace mrt
