#include "mrt/level/LevelEdit.h"

#include "mrt/util/Check.h"

#include <algorithm>

namespace mrt {
namespace {

bool sameMaterials(const Materials& a, const Materials& b) {
    return a == b && a.extra == b.extra;
}

/// Every field equal, also those a file does not hold: the history must be exact.
bool sameElement(const Light& a, const Light& b) {
    return a == b && a.direction == b.direction && a.innerAngle == b.innerAngle &&
           a.outerAngle == b.outerAngle;
}
template <typename T> bool sameElement(const T& a, const T& b) {
    return a == b;
}

std::vector<Cell>& listOf(Level& level, const Cell*) {
    return level.cells;
}
std::vector<Light>& listOf(Level& level, const Light*) {
    return level.lights;
}
std::vector<Object>& listOf(Level& level, const Object*) {
    return level.objects;
}

const char* listName(const Cell*) {
    return "cells";
}
const char* listName(const Light*) {
    return "lights";
}
const char* listName(const Object*) {
    return "objects";
}

/// Turn `list` from `from` into `to` at `index` (insert, erase or replace). The element
/// there must be `from`: anything else means the history and the level have diverged.
template <typename T>
void applyElement(std::vector<T>& list, int index, const std::optional<T>& from,
                  const std::optional<T>& to) {
    const auto size = static_cast<int>(list.size());
    const auto at = list.begin() + index;
    if (!from) {
        MRT_CHECK(index >= 0 && index <= size, "insert into %s at %d of %d",
                  listName(static_cast<const T*>(nullptr)), index, size);
        list.insert(at, *to);
        return;
    }
    MRT_CHECK(index >= 0 && index < size, "change %s[%d] of %d",
              listName(static_cast<const T*>(nullptr)), index, size);
    MRT_CHECK(sameElement(*at, *from), "%s[%d] is not what the history recorded",
              listName(static_cast<const T*>(nullptr)), index);
    if (to)
        *at = *to;
    else
        list.erase(at);
}

} // namespace

void LevelEdit::record(Change change) {
    // Fold a replace into a replace of the same element just before it: a drag of a light
    // over a hundred frames keeps one change, and a drag back to the start keeps none.
    if (!m_changes.empty() && m_changes.back().index() == change.index()) {
        bool merged = false;
        bool noOp = false;
        std::visit(
            [&](auto& last) {
                using C = std::decay_t<decltype(last)>;
                auto& next = std::get<C>(change);
                if constexpr (requires { last.index; }) {
                    if (last.before && last.after && next.before && next.after &&
                        last.index == next.index) {
                        last.after = std::move(next.after);
                        merged = true;
                        noOp = sameElement(*last.before, *last.after);
                    }
                } else {
                    last.after = std::move(next.after);
                    merged = true;
                    if constexpr (std::is_same_v<C, ValueChange<Materials>>)
                        noOp = sameMaterials(last.before, last.after);
                    else
                        noOp = last.before == last.after;
                }
            },
            m_changes.back());
        if (merged) {
            if (noOp)
                m_changes.pop_back();
            return;
        }
    }
    m_changes.push_back(std::move(change));
}

void LevelEdit::insertCell(Level& level, int index, Cell cell) {
    ElementChange<Cell> c{index, std::nullopt, std::move(cell)};
    applyElement(level.cells, index, c.before, c.after);
    record(std::move(c));
}

void LevelEdit::eraseCell(Level& level, int index) {
    MRT_CHECK(index >= 0 && index < static_cast<int>(level.cells.size()), "erase cell %d", index);
    ElementChange<Cell> c{index, level.cells[static_cast<std::size_t>(index)], std::nullopt};
    applyElement(level.cells, index, c.before, c.after);
    record(std::move(c));
}

void LevelEdit::replaceCell(Level& level, int index, Cell cell) {
    MRT_CHECK(index >= 0 && index < static_cast<int>(level.cells.size()), "replace cell %d", index);
    Cell& slot = level.cells[static_cast<std::size_t>(index)];
    if (slot == cell)
        return;
    ElementChange<Cell> c{index, slot, std::move(cell)};
    slot = *c.after;
    record(std::move(c));
}

void LevelEdit::insertLight(Level& level, int index, Light light) {
    ElementChange<Light> c{index, std::nullopt, std::move(light)};
    applyElement(level.lights, index, c.before, c.after);
    record(std::move(c));
}

void LevelEdit::eraseLight(Level& level, int index) {
    MRT_CHECK(index >= 0 && index < static_cast<int>(level.lights.size()), "erase light %d", index);
    ElementChange<Light> c{index, level.lights[static_cast<std::size_t>(index)], std::nullopt};
    applyElement(level.lights, index, c.before, c.after);
    record(std::move(c));
}

void LevelEdit::replaceLight(Level& level, int index, Light light) {
    MRT_CHECK(index >= 0 && index < static_cast<int>(level.lights.size()), "replace light %d",
              index);
    Light& slot = level.lights[static_cast<std::size_t>(index)];
    if (sameElement(slot, light))
        return;
    ElementChange<Light> c{index, slot, std::move(light)};
    slot = *c.after;
    record(std::move(c));
}

void LevelEdit::insertObject(Level& level, int index, Object object) {
    ElementChange<Object> c{index, std::nullopt, std::move(object)};
    applyElement(level.objects, index, c.before, c.after);
    record(std::move(c));
}

void LevelEdit::eraseObject(Level& level, int index) {
    MRT_CHECK(index >= 0 && index < static_cast<int>(level.objects.size()), "erase object %d",
              index);
    ElementChange<Object> c{index, level.objects[static_cast<std::size_t>(index)], std::nullopt};
    applyElement(level.objects, index, c.before, c.after);
    record(std::move(c));
}

void LevelEdit::replaceObject(Level& level, int index, Object object) {
    MRT_CHECK(index >= 0 && index < static_cast<int>(level.objects.size()), "replace object %d",
              index);
    Object& slot = level.objects[static_cast<std::size_t>(index)];
    if (slot == object)
        return;
    ElementChange<Object> c{index, slot, std::move(object)};
    slot = *c.after;
    record(std::move(c));
}

void LevelEdit::replaceMaterials(Level& level, Materials materials) {
    if (sameMaterials(level.materials, materials))
        return;
    ValueChange<Materials> c{level.materials, std::move(materials)};
    level.materials = c.after;
    record(std::move(c));
}

void LevelEdit::replaceSettings(Level& level, Json settings) {
    if (level.settings == settings)
        return;
    ValueChange<Json> c{level.settings, std::move(settings)};
    level.settings = c.after;
    record(std::move(c));
}

void LevelEdit::replaceName(Level& level, std::string name) {
    if (level.name == name)
        return;
    NameChange c{level.name, std::move(name)};
    level.name = c.after;
    record(std::move(c));
}

void LevelEdit::redo(Level& level) const {
    for (const Change& change : m_changes) {
        std::visit(
            [&](const auto& c) {
                if constexpr (requires { c.index; }) {
                    using T = typename std::decay_t<decltype(c.before)>::value_type;
                    applyElement(listOf(level, static_cast<const T*>(nullptr)), c.index, c.before,
                                 c.after);
                } else if constexpr (std::is_same_v<std::decay_t<decltype(c)>,
                                                    ValueChange<Materials>>) {
                    level.materials = c.after;
                } else if constexpr (std::is_same_v<std::decay_t<decltype(c)>, ValueChange<Json>>) {
                    level.settings = c.after;
                } else {
                    level.name = c.after;
                }
            },
            change);
    }
}

void LevelEdit::undo(Level& level) const {
    for (auto it = m_changes.rbegin(); it != m_changes.rend(); ++it) {
        std::visit(
            [&](const auto& c) {
                if constexpr (requires { c.index; }) {
                    using T = typename std::decay_t<decltype(c.before)>::value_type;
                    applyElement(listOf(level, static_cast<const T*>(nullptr)), c.index, c.after,
                                 c.before);
                } else if constexpr (std::is_same_v<std::decay_t<decltype(c)>,
                                                    ValueChange<Materials>>) {
                    level.materials = c.before;
                } else if constexpr (std::is_same_v<std::decay_t<decltype(c)>, ValueChange<Json>>) {
                    level.settings = c.before;
                } else {
                    level.name = c.before;
                }
            },
            *it);
    }
}

void LevelEdit::append(LevelEdit&& later) {
    for (Change& change : later.m_changes)
        record(std::move(change));
    later.m_changes.clear();
}

ChangeSummary LevelEdit::summary() const {
    ChangeSummary out;
    auto addCell = [&](const Cell& cell) {
        const CellCoord coord{cell.x, cell.z};
        if (std::find(out.cells.begin(), out.cells.end(), coord) == out.cells.end())
            out.cells.push_back(coord);
    };
    for (const Change& change : m_changes) {
        std::visit(
            [&](const auto& c) {
                using C = std::decay_t<decltype(c)>;
                if constexpr (std::is_same_v<C, ElementChange<Cell>>) {
                    if (c.before)
                        addCell(*c.before);
                    if (c.after)
                        addCell(*c.after);
                    if (!c.before || !c.after || c.before->module != c.after->module ||
                        c.before->rotation != c.after->rotation || c.before->x != c.after->x ||
                        c.before->z != c.after->z)
                        out.layout = true;
                    if (c.before && c.after && !(c.before->material == c.after->material))
                        out.cellMaterials = true;
                } else if constexpr (std::is_same_v<C, ElementChange<Light>>) {
                    out.lights = true;
                } else if constexpr (std::is_same_v<C, ElementChange<Object>>) {
                    out.objects = true;
                } else if constexpr (std::is_same_v<C, ValueChange<Materials>>) {
                    out.materials = true;
                } else if constexpr (std::is_same_v<C, ValueChange<Json>>) {
                    out.settings = true;
                } else {
                    out.name = true;
                }
            },
            change);
    }
    return out;
}

} // namespace mrt
