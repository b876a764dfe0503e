#include "mrt/level/LevelEditor.h"

#include "mrt/util/Check.h"

namespace mrt {

LevelEditor::LevelEditor(Level level) : m_level(std::move(level)) {}

Status LevelEditor::apply(const Command& command) {
    LevelEdit edit;
    if (Status s = executeCommand(m_level, command, edit); !s) {
        MRT_CHECK(edit.empty(), "a refused command changed the level");
        return s;
    }
    if (edit.empty())
        return {};
    logChange(edit.summary());
    // The clean state was among the redo steps: it cannot be reached any more.
    if (m_cleanDepth && *m_cleanDepth > m_undo.size())
        m_cleanDepth.reset();
    m_redo.clear();
    if (m_group) {
        if (!m_group->named && m_group->edit.empty())
            m_group->name = commandName(command);
        m_group->edit.append(std::move(edit));
    } else {
        m_undo.push_back({commandName(command), std::move(edit)});
    }
    return {};
}

bool LevelEditor::undo() {
    if (m_group)
        closeGroup();
    if (m_undo.empty())
        return false;
    Step step = std::move(m_undo.back());
    m_undo.pop_back();
    step.edit.undo(m_level);
    logChange(step.edit.summary());
    m_redo.push_back(std::move(step));
    return true;
}

bool LevelEditor::redo() {
    if (m_group || m_redo.empty())
        return false;
    Step step = std::move(m_redo.back());
    m_redo.pop_back();
    step.edit.redo(m_level);
    logChange(step.edit.summary());
    m_undo.push_back(std::move(step));
    return true;
}

std::string LevelEditor::undoName() const {
    if (m_group && !m_group->edit.empty())
        return m_group->name;
    return m_undo.empty() ? std::string() : m_undo.back().name;
}

std::string LevelEditor::redoName() const {
    return canRedo() ? m_redo.back().name : std::string();
}

void LevelEditor::beginGroup(std::string name) {
    if (m_group) {
        ++m_group->depth;
        return;
    }
    m_group = Group{name, {}, 1, !name.empty()};
}

void LevelEditor::endGroup() {
    MRT_CHECK(m_group.has_value(), "endGroup() without beginGroup()");
    if (--m_group->depth == 0)
        closeGroup();
}

void LevelEditor::cancelGroup() {
    MRT_CHECK(m_group.has_value(), "cancelGroup() without beginGroup()");
    Group group = std::move(*m_group);
    m_group.reset();
    if (group.edit.empty())
        return;
    group.edit.undo(m_level);
    logChange(group.edit.summary());
}

void LevelEditor::closeGroup() {
    Group group = std::move(*m_group);
    m_group.reset();
    if (!group.edit.empty())
        m_undo.push_back({std::move(group.name), std::move(group.edit)});
}

bool LevelEditor::dirty() const {
    if (m_group && !m_group->edit.empty())
        return true;
    return !m_cleanDepth || *m_cleanDepth != m_undo.size();
}

void LevelEditor::markClean() {
    if (m_group)
        closeGroup();
    m_cleanDepth = m_undo.size();
}

void LevelEditor::setLevel(Level level) {
    m_level = std::move(level);
    m_undo.clear();
    m_redo.clear();
    m_group.reset();
    m_cleanDepth = 0;
    ++m_editCount;
    m_resetCount = m_editCount;
    m_log.clear();
}

void LevelEditor::logChange(ChangeSummary summary) {
    ++m_editCount;
    m_log.emplace_back(m_editCount, std::move(summary));
    if (m_log.size() > kChangeLogSize)
        m_log.pop_front();
}

std::optional<ChangeSummary> LevelEditor::changesSince(std::uint64_t count) const {
    if (count > m_editCount || count < m_resetCount)
        return std::nullopt;
    ChangeSummary out;
    if (count == m_editCount)
        return out;
    // The log holds consecutive counts; it must reach back to the change right after `count`.
    if (m_log.empty() || m_log.front().first > count + 1)
        return std::nullopt;
    for (const auto& [after, summary] : m_log)
        if (after > count)
            out.merge(summary);
    return out;
}

} // namespace mrt
