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

TEST(InModuleTransfer, TruncatedBouncesAreTheSeriesOfTheInverse) {
    // T_N = P + P^2 + ... + P^N with P = F rho, the one-bounce transfer: T_2 - T_1 is P^2
    // exactly, every bounce adds light (P has no negative entry), and the light still missing
    // after N bounces shrinks by at least rho per bounce (by reciprocity a bounce returns at
    // most rho of the flux it starts from), so at rho 0.6 sixty bounces are the inverse to
    // round-off (0.6^60 = 5e-14).
    Materials grey;
    grey.floor = grey.ceiling = grey.wall = {0.6, 0.6, 0.6};
    const ModuleMesh mesh(ModuleType::DeadEnd, 4, 4.0);
    const Eigen::MatrixXd all = computeInModuleTransfer(mesh, grey).transfer[0];
    const Eigen::MatrixXd p = computeInModuleTransfer(mesh, grey, 1).transfer[0];
    const Eigen::MatrixXd t2 = computeInModuleTransfer(mesh, grey, 2).transfer[0];
    EXPECT_LE((t2 - p - p * p).norm(), 1e-12 * t2.norm());
    EXPECT_GE(p.minCoeff(), 0.0);

    const int n = static_cast<int>(mesh.vertices().size());
    Eigen::VectorXd area(n);
    for (int i = 0; i < n; ++i)
        area(i) = mesh.vertices()[i].area;
    const Eigen::VectorXd ed = Eigen::VectorXd::Ones(n);
    auto flux = [&](const Eigen::MatrixXd& t) { return area.dot(t * ed); };
    const double total = flux(all);
    double missing = total; // before any bounce: all of it
    Eigen::MatrixXd previous = Eigen::MatrixXd::Zero(n, n);
    for (int bounces = 1; bounces <= 8; ++bounces) {
        const Eigen::MatrixXd t = computeInModuleTransfer(mesh, grey, bounces).transfer[0];
        EXPECT_GE((t - previous).minCoeff(), -1e-15) << bounces;
        const double left = total - flux(t);
        EXPECT_GT(left, 0) << bounces;
        EXPECT_LE(left, 0.6 * missing * (1 + 1e-12)) << bounces;
        missing = left;
        previous = t;
    }
    const Eigen::MatrixXd sixty = computeInModuleTransfer(mesh, grey, 60).transfer[0];
    EXPECT_LE((sixty - all).norm(), 1e-10 * all.norm());
}
