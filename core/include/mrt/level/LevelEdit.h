#pragma once

#include "mrt/level/ChangeSummary.h"
#include "mrt/level/Command.h"
#include "mrt/level/Level.h"

#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace mrt {

/// The exact changes one command (or a group of them) made to a level, as primitive
/// insert / erase / replace steps: redo replays them, undo reverses them in reverse order, so
/// both restore the level exactly (element order and unknown keys included).
class LevelEdit {
public:
    // Each of these changes `level` and records the change; a replace by an equal value
    // records nothing.

    /// Insert `cell` at `index` of Level::cells.
    void insertCell(Level& level, int index, Cell cell);
    /// Erase Level::cells[index].
    void eraseCell(Level& level, int index);
    /// Replace Level::cells[index] by `cell`.
    void replaceCell(Level& level, int index, Cell cell);
    /// Insert `light` at `index` of Level::lights.
    void insertLight(Level& level, int index, Light light);
    /// Erase Level::lights[index].
    void eraseLight(Level& level, int index);
    /// Replace Level::lights[index] by `light` (every field counts, also unsaved ones).
    void replaceLight(Level& level, int index, Light light);
    /// Insert `object` at `index` of Level::objects.
    void insertObject(Level& level, int index, Object object);
    /// Erase Level::objects[index].
    void eraseObject(Level& level, int index);
    /// Replace Level::objects[index] by `object`.
    void replaceObject(Level& level, int index, Object object);
    /// Replace the level-wide materials (unknown keys included).
    void replaceMaterials(Level& level, Materials materials);
    /// Replace the level's settings object.
    void replaceSettings(Level& level, Json settings);
    /// Replace the level's name.
    void replaceName(Level& level, std::string name);

    /// Apply the recorded changes again, in order, to the level as it was before them.
    void redo(Level& level) const;
    /// Reverse the recorded changes, last first, on the level as it was after them.
    void undo(Level& level) const;
    /// Append the changes of a later edit (a drag or stroke becomes one edit).
    void append(LevelEdit&& later);
    /// True when the edit changes nothing.
    bool empty() const { return m_changes.empty(); }
    /// Number of primitive changes recorded.
    std::size_t size() const { return m_changes.size(); }
    /// What the edit touches.
    ChangeSummary summary() const;

private:
    /// An element of a list: no `before` is an insert, no `after` an erase, both a replace.
    template <typename T> struct ElementChange {
        int index = 0;
        std::optional<T> before, after;
    };
    /// A whole value replaced.
    template <typename T> struct ValueChange { T before, after; };
    struct NameChange {
        std::string before, after;
    };
    using Change = std::variant<ElementChange<Cell>, ElementChange<Light>, ElementChange<Object>,
                                ValueChange<Materials>, ValueChange<Json>, NameChange>;

    void record(Change change);

    std::vector<Change> m_changes;
};

} // namespace mrt
