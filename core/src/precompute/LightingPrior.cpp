#include "mrt/precompute/LightingPrior.h"

#include "mrt/transport/DirectLight.h"

#include <algorithm>
#include <cmath>

namespace mrt {

namespace {

/// Van der Corput radical inverse in `base`: the coordinates of a Halton sequence.
double radicalInverse(int index, int base) {
    double result = 0, scale = 1.0 / base;
    for (int i = index; i > 0; i /= base, scale /= base)
        result += (i % base) * scale;
    return result;
}

/// Total open sides over the five types (12 for the shipped modules).
int totalOpenSides() {
    int sides = 0;
    for (ModuleType t : kAllModuleTypes)
        sides += openSidesAtRotation0(t).count();
    return sides;
}

/// The world point at (lateral, height, depth) beyond `side` of a cell [0, s]^3: lateral runs
/// along the side, depth outwards from its plane.
Vec3 beyondSide(Side side, double lateral, double height, double depth, double s) {
    switch (side) {
    case Side::North: return {lateral, height, -depth};
    case Side::South: return {s - lateral, height, s + depth};
    case Side::East: return {s + depth, height, lateral};
    case Side::West: return {-depth, height, s - lateral};
    }
    return {};
}

} // namespace

int PriorSettings::interiorGrid() const {
    // Three sevenths of the samples go inside the cells, the rest through the openings.
    const double perType = std::max(1, samples) * 3.0 / 7.0 / kModuleTypeCount;
    return std::max(1, static_cast<int>(std::lround(std::cbrt(perType))));
}

int PriorSettings::samplesPerOpenSide() const {
    const int g = interiorGrid();
    const int rest = samples - kModuleTypeCount * g * g * g;
    return std::max(2, (rest + totalOpenSides() - 1) / totalOpenSides());
}

int PriorSettings::samplesFor(ModuleType type) const {
    const int g = interiorGrid();
    return g * g * g + samplesPerOpenSide() * openSidesAtRotation0(type).count();
}

void LightingPrior::append(PriorSampleSet set) { m_sets.push_back(std::move(set)); }

int LightingPrior::sampleCount() const {
    int n = 0;
    for (const auto& s : m_sets)
        n += static_cast<int>(s.columns.cols());
    return n;
}

Eigen::MatrixXd LightingPrior::matrix() const {
    const Eigen::Index rows = m_sets.empty() ? 0 : m_sets.front().columns.rows();
    Eigen::MatrixXd out(rows, sampleCount());
    Eigen::Index col = 0;
    for (const auto& s : m_sets) {
        out.middleCols(col, s.columns.cols()) = s.columns;
        col += s.columns.cols();
    }
    return out;
}

std::vector<Light> interiorPriorLights(const PriorSettings& settings, double cellSize) {
    const int g = settings.interiorGrid();
    std::vector<Light> lights;
    lights.reserve(static_cast<std::size_t>(g) * g * g);
    for (int i = 0; i < g; ++i)
        for (int j = 0; j < g; ++j)
            for (int k = 0; k < g; ++k) {
                Light light;
                light.intensity = {1, 1, 1};
                auto at = [&](int n) { return cellSize * (0.1 + 0.8 * (n + 0.5) / g); };
                light.position = {at(i), at(j), at(k)};
                lights.push_back(light);
            }
    return lights;
}

Light openingPriorLight(Side side, int index, double cellSize) {
    const double s = cellSize;
    // Halton points over (lateral, height, depth): lateral reaches a quarter cell beyond the
    // opening's edges for grazing light, depth runs up to two cells out, denser near the
    // opening (where light is strongest and most varied).
    const double lateral = s * (-0.25 + 1.5 * radicalInverse(index, 2));
    const double height = s * (0.1 + 0.8 * radicalInverse(index, 3));
    const double u = radicalInverse(index, 5);
    const double depth = s * (0.05 + 1.95 * u * u);
    Light light;
    light.intensity = {1, 1, 1};
    light.position = beyondSide(side, lateral, height, depth, s);
    if (index % 2 == 0) {
        // A spot aimed at a point inside the cell, cone between 15 and 60 degrees.
        light.type = LightType::Spot;
        const Vec3 target{s * (0.1 + 0.8 * radicalInverse(index, 7)),
                          s * (0.05 + 0.9 * radicalInverse(index, 11)),
                          s * (0.1 + 0.8 * radicalInverse(index, 13))};
        light.direction = normalize(target - light.position);
        light.outerAngle = 15 + 45 * radicalInverse(index, 17);
        light.innerAngle = 0.6 * light.outerAngle;
    }
    return light;
}

Eigen::VectorXd moduleDirectIrradiance(const ModuleMesh& mesh, const Light& light) {
    const double s = mesh.cellSize();
    const double rMin = minLightDistance(s, mesh.resolution());
    const SideSet open = openSidesAtRotation0(mesh.type());
    const Vec3& l = light.position;
    const bool inside = l.x >= 0 && l.x <= s && l.y >= 0 && l.y <= s && l.z >= 0 && l.z <= s;
    const auto& verts = mesh.vertices();
    Eigen::VectorXd e(static_cast<Eigen::Index>(verts.size()));
    for (std::size_t i = 0; i < verts.size(); ++i) {
        const ModuleVertex& v = verts[i];
        double value = unshadowedIrradiance(light, v.position, v.normal, rMin).x;
        if (value > 0 && !inside) {
            // Where does the segment light -> vertex enter the cube? The slab with the latest
            // entry parameter names the face it crosses.
            const Vec3 d = v.position - l;
            double tEnter = 0;
            int enterAxis = -1;
            for (int a = 0; a < 3; ++a) {
                if (l[a] >= 0 && l[a] <= s)
                    continue;
                const double t = ((l[a] < 0 ? 0.0 : s) - l[a]) / d[a];
                if (t > tEnter) {
                    tEnter = t;
                    enterAxis = a;
                }
            }
            bool visible = false;
            if (enterAxis == 0 || enterAxis == 2) {
                const Vec3 q = l + d * tEnter;
                const Side side = enterAxis == 0 ? (l.x < 0 ? Side::West : Side::East)
                                                 : (l.z < 0 ? Side::North : Side::South);
                const int other = enterAxis == 0 ? 2 : 0;
                const double tol = 1e-9 * s;
                visible = open.has(side) && q.y >= -tol && q.y <= s + tol &&
                          q[other] >= -tol && q[other] <= s + tol;
            }
            if (!visible)
                value = 0;
        }
        e(static_cast<Eigen::Index>(i)) = value;
    }
    return e;
}

LightingPrior buildLightingPrior(const ModuleMesh& mesh, const PriorSettings& settings) {
    LightingPrior prior;
    const Eigen::Index n = static_cast<Eigen::Index>(mesh.vertices().size());
    auto toSet = [&](const char* name, const std::vector<Eigen::VectorXd>& columns) {
        PriorSampleSet set{name, Eigen::MatrixXd(n, static_cast<Eigen::Index>(columns.size()))};
        for (std::size_t c = 0; c < columns.size(); ++c)
            set.columns.col(static_cast<Eigen::Index>(c)) = columns[c];
        prior.append(std::move(set));
    };

    std::vector<Eigen::VectorXd> interior;
    for (const Light& light : interiorPriorLights(settings, mesh.cellSize()))
        interior.push_back(moduleDirectIrradiance(mesh, light));
    toSet("interior", interior);

    // Each open side gets its count of samples that light something: a light whose segment
    // to every vertex crosses a wall (a spot aimed at a wall's outside, a grazing light
    // beside the opening) is skipped and the sequence continues.
    std::vector<Eigen::VectorXd> openings;
    const int perSide = settings.samplesPerOpenSide();
    for (Side side : kAllSides) {
        if (!openSidesAtRotation0(mesh.type()).has(side))
            continue;
        int kept = 0;
        for (int index = 1; kept < perSide && index <= 8 * perSide; ++index) {
            Eigen::VectorXd e =
                moduleDirectIrradiance(mesh, openingPriorLight(side, index, mesh.cellSize()));
            if (e.maxCoeff() > 0) {
                openings.push_back(std::move(e));
                ++kept;
            }
        }
    }
    toSet("openings", openings);
    return prior;
}

} // namespace mrt
