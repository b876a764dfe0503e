// Thousands of random commands, then undo all / redo all: the history must be exact.
#include "mrt/level/LevelEditor.h"

#include "mrt/level/AutoTile.h"
#include "mrt/level/LevelIO.h"

#include <gtest/gtest.h>

#include <random>

namespace mrt {
namespace {

/// Equal in every field, also those a file does not hold (a point light's cone): undo must
/// restore the model exactly, not only its saved form.
void expectIdentical(const Level& a, const Level& b, const std::string& what) {
    ASSERT_EQ(levelDifference(a, b), "") << what;
    ASSERT_TRUE(a == b) << what;
    ASSERT_EQ(a.lights.size(), b.lights.size()) << what;
    for (std::size_t i = 0; i < a.lights.size(); ++i) {
        EXPECT_EQ(a.lights[i].direction, b.lights[i].direction) << what << ": light " << i;
        EXPECT_EQ(a.lights[i].innerAngle, b.lights[i].innerAngle) << what << ": light " << i;
        EXPECT_EQ(a.lights[i].outerAngle, b.lights[i].outerAngle) << what << ": light " << i;
    }
}

/// Random commands over a 7 x 7 area, mostly valid, some refused (which must change nothing).
class RandomCommands {
public:
    explicit RandomCommands(unsigned seed) : m_rng(seed) {}

    Command next(const Level& level) {
        const int kind = pick(0, 19);
        const int x = pick(-1, 5), z = pick(-1, 5);
        const int lights = static_cast<int>(level.lights.size());
        const int objects = static_cast<int>(level.objects.size());
        switch (kind) {
        case 0: return PlaceModule{x, z, randomType(), 90 * pick(0, 3)};
        case 1: return EraseCell{x, z, pick(0, 1) == 1};
        case 2: return RotateCell{x, z, pick(0, 1) == 1};
        case 3: return SetModuleType{x, z, randomType()};
        case 4:
        case 5: {
            PaintCells paint;
            paint.erase = kind == 5;
            for (int i = pick(1, 4); i > 0; --i)
                paint.cells.push_back({pick(-1, 5), pick(-1, 5)});
            return paint;
        }
        case 6: return AddLight{randomLight()};
        case 7: return MoveLight{pick(0, lights), randomPoint()};
        case 8: return EditLight{pick(0, lights), randomLight()};
        case 9: return RemoveLight{pick(0, lights)};
        case 10: return AddObject{randomObject()};
        case 11: return MoveObject{pick(0, objects), randomPoint()};
        case 12: return EditObject{pick(0, objects), randomObject()};
        case 13: return RemoveObject{pick(0, objects)};
        case 14: return SetLevelMaterial{randomGroup(), randomAlbedo()};
        case 15:
            return SetCellMaterial{x, z, randomGroup(),
                                   pick(0, 2) == 0 ? std::optional<Vec3>() : randomAlbedo()};
        case 16: {
            const char* keys[] = {"exposure", "resolution", "notes"};
            const std::string key = keys[pick(0, 2)];
            if (pick(0, 3) == 0)
                return SetSetting{key, std::nullopt};
            return SetSetting{key, Json(pick(-3, 3))};
        }
        case 17: return RenameLevel{"level " + std::to_string(pick(0, 5))};
        case 18: return MoveLight{pick(0, lights), randomPoint()}; // drags are common
        default: return PaintCells{{{x, z}}};
        }
    }

    int pick(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(m_rng); }

private:
    ModuleType randomType() { return kAllModuleTypes[static_cast<std::size_t>(pick(0, 4))]; }
    SurfaceGroup randomGroup() { return static_cast<SurfaceGroup>(pick(0, 2)); }
    double uniform(double lo, double hi) {
        return std::uniform_real_distribution<double>(lo, hi)(m_rng);
    }
    Vec3 randomPoint() { return {uniform(-2, 22), uniform(0, 4), uniform(-2, 22)}; }
    Vec3 randomAlbedo() {
        // One in ten is out of range, and refused.
        return {uniform(0, 1), pick(0, 9) == 0 ? 1.5 : uniform(0, 1), uniform(0, 1)};
    }
    Light randomLight() {
        Light l;
        l.type = pick(0, 1) ? LightType::Spot : LightType::Point;
        l.position = randomPoint();
        l.intensity = {uniform(0, 30), uniform(0, 30), pick(0, 9) == 0 ? -1.0 : uniform(0, 30)};
        l.direction = {uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)};
        l.innerAngle = uniform(0, 20);
        l.outerAngle = uniform(20, 89);
        if (pick(0, 3) == 0)
            l.extra["tag"] = pick(0, 9);
        return l;
    }
    Object randomObject() {
        Object o;
        o.position = randomPoint();
        o.radius = pick(0, 9) == 0 ? -0.5 : uniform(0.1, 1);
        return o;
    }

    std::mt19937 m_rng;
};

Level startLevel() {
    Result<Level> level = loadLevel(std::string(MRT_SOURCE_DIR) + "/levels/default.json");
    EXPECT_TRUE(level.ok()) << level.error();
    Level l = *level;
    // Unknown keys everywhere: they must survive every edit and undo.
    l.extra["editor_camera"] = {{"yaw", 30}};
    l.cells[2].extra["tag"] = "door";
    l.cells[4].material.extra["shininess"] = 3;
    l.materials.extra["trim"] = Json::array({0.1, 0.2, 0.3});
    l.lights[0].extra["flicker"] = true;
    return l;
}

TEST(EditorProperty, UndoAllGivesTheStartRedoAllTheEnd) {
    for (unsigned seed : {1u, 2u, 3u}) {
        SCOPED_TRACE("seed " + std::to_string(seed));
        const Level start = startLevel();
        LevelEditor editor(start);
        RandomCommands random(seed);
        // The level after each recorded step, to check every undo on the way back.
        std::vector<Level> states = {start};
        int applied = 0, refused = 0, groups = 0;
        for (int i = 0; i < 3000; ++i) {
            // Now and then a drag: several commands as one step.
            const bool group = random.pick(0, 19) == 0;
            if (group) {
                editor.beginGroup();
                ++groups;
            }
            for (int n = group ? random.pick(2, 8) : 1; n > 0; --n) {
                const Level before = editor.level();
                const std::size_t undoBefore = editor.undoCount();
                const Command command = random.next(editor.level());
                if (Status s = editor.apply(command); s.ok()) {
                    ++applied;
                } else {
                    ++refused;
                    expectIdentical(editor.level(), before, "refused " + commandName(command));
                    ASSERT_EQ(editor.undoCount(), undoBefore);
                }
            }
            if (group)
                editor.endGroup();
            if (editor.undoCount() == states.size()) // a new step was recorded
                states.push_back(editor.level());
            ASSERT_EQ(editor.undoCount() + 1, states.size());
        }
        EXPECT_GT(applied, 2000);
        EXPECT_GT(refused, 50);
        EXPECT_GT(groups, 50);
        EXPECT_GT(editor.level().cells.size(), 5u);
        const Level end = editor.level();

        for (std::size_t step = states.size() - 1; step > 0; --step) {
            ASSERT_TRUE(editor.undo());
            expectIdentical(editor.level(), states[step - 1],
                            "after undoing to step " + std::to_string(step - 1));
        }
        EXPECT_FALSE(editor.canUndo());
        expectIdentical(editor.level(), start, "after undo all");
        EXPECT_FALSE(editor.dirty());

        while (editor.redo()) {
        }
        expectIdentical(editor.level(), end, "after redo all");
    }
}

TEST(EditorProperty, RandomPaintsAndErasesKeepTheAutoTileRule) {
    LevelEditor editor;
    RandomCommands random(7);
    for (int i = 0; i < 3000; ++i) {
        const int kind = random.pick(0, 2);
        PaintCells stroke;
        stroke.erase = kind == 1;
        for (int n = random.pick(1, 3); n > 0; --n)
            stroke.cells.push_back({random.pick(0, 6), random.pick(0, 6)});
        if (kind == 2) {
            const CellCoord c = stroke.cells[0];
            ASSERT_TRUE(editor.apply(EraseCell{c.x, c.z, true}).ok() ||
                        editor.level().findCell(c.x, c.z) < 0);
        } else {
            ASSERT_TRUE(editor.apply(stroke).ok());
        }
        // Every painted cell opens exactly towards its painted neighbours (an isolated cell:
        // a dead end facing north).
        for (const Cell& cell : editor.level().cells) {
            const SideSet painted = occupiedNeighbours(editor.level(), cell.x, cell.z);
            const SideSet open = openSides(cell.module, cell.rotation);
            if (painted.count() == 0) {
                ASSERT_EQ(cell.module, ModuleType::DeadEnd) << "step " << i;
                ASSERT_EQ(cell.rotation, 0) << "step " << i;
            } else {
                ASSERT_EQ(open.bits, painted.bits)
                    << "step " << i << ": cell (" << cell.x << ", " << cell.z << ")";
            }
        }
    }
    EXPECT_GT(editor.level().cells.size(), 5u);
    while (editor.undo()) {
    }
    EXPECT_TRUE(editor.level().cells.empty());
}

} // namespace
} // namespace mrt
