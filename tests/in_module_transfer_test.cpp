#include "TestLevels.h"

#include "mrt/precompute/InModuleTransfer.h"

#include <gtest/gtest.h>

using namespace mrt;

// A one-module level solved by the reference and by T e_d must agree to round-off: both use
// the same patches and form factors, T just folds all bounces into one matrix.
TEST(InModuleTransfer, OneModuleLevelMatchesTheReference) {
    for (int rotation : {0, 90, 270}) {
        Level level;
        level.cells = {test::cell(3, -1, ModuleType::Corner, rotation)};
        level.materials.wall = {0.8, 0.3, 0.1};
        level.lights.push_back(test::pointLight({13.1, 2.7, -2.4}, {20, 12, 6}));
        level.lights.push_back(test::pointLight({14.5, 1.1, -3.6}, {3, 5, 9}));
        const test::Solved ref = test::solveLevel(level, 5, 1e-12);

        const ModuleMesh& mesh = ref.mesh.moduleMesh(ModuleType::Corner);
        const InModuleTransfer t = computeInModuleTransfer(mesh, level.materials);
        ASSERT_FALSE(t.grey);
        const int n = static_cast<int>(mesh.vertices().size());
        for (int c = 0; c < 3; ++c) {
            Eigen::VectorXd ed(n);
            for (int i = 0; i < n; ++i)
                ed(i) = ref.direct[i][c]; // level vertex i is local vertex i of the only cell
            const Eigen::VectorXd eind = t.transfer[c] * ed;
            for (int i = 0; i < n; ++i)
                ASSERT_NEAR(eind(i), ref.solution.indirect[i][c], 1e-6 * (1 + eind(i)))
                    << "rotation " << rotation << " channel " << c << " vertex " << i;
        }
    }
}

TEST(InModuleTransfer, GreyAlbedoNeedsOneChannelAndTheOpeningLosesLight) {
    // A dead end's single opening loses light, so its total transfer stays below the closed
    // bound rho / (1 - rho); with grey albedo one matrix serves all channels.
    Materials grey;
    grey.floor = grey.ceiling = grey.wall = {0.6, 0.6, 0.6};
    ModuleMesh mesh(ModuleType::DeadEnd, 4, 4.0);
    const InModuleTransfer t = computeInModuleTransfer(mesh, grey);
    EXPECT_TRUE(t.grey);
    const int n = static_cast<int>(mesh.vertices().size());
    Eigen::VectorXd ed = Eigen::VectorXd::Ones(n), area(n);
    for (int i = 0; i < n; ++i)
        area(i) = mesh.vertices()[i].area;
    const double ratio = area.dot(t.transfer[0] * ed) / area.dot(ed);
    EXPECT_LT(ratio, 0.6 / 0.4);
    EXPECT_GT(ratio, 0.5 * 0.6 / 0.4);
}
