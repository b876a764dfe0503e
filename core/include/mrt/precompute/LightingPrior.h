#pragma once

#include "mrt/geometry/ModuleMesh.h"
#include "mrt/level/Level.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace mrt {

/// How many light samples the prior draws. The default, 2520 summed over the five types,
/// is the CEDEC 2012 demo's count.
struct PriorSettings {
    int samples = 2520; ///< target total over the five module types

    /// Point lights per axis of the interior grid (grid^3 lights per type).
    int interiorGrid() const;
    /// Lights beyond each open side (half point lights, half spots aimed into the cell).
    int samplesPerOpenSide() const;
    /// Samples one module type gets: interiorGrid^3 + samplesPerOpenSide * open sides.
    int samplesFor(ModuleType type) const;
};

/// A named block of samples; each column is a direct-irradiance pattern at the module's
/// vertices (W/m^2 for a light of intensity 1 W/sr).
struct PriorSampleSet {
    std::string name;
    Eigen::MatrixXd columns;
};

/// The lighting prior of one module type: direct-light patterns the user is likely to
/// produce. Sets are appended, so later stages (interfaces) add the light they inject.
class LightingPrior {
public:
    void append(PriorSampleSet set);
    const std::vector<PriorSampleSet>& sets() const { return m_sets; }
    int sampleCount() const;
    /// All sets side by side, vertices x samples.
    Eigen::MatrixXd matrix() const;

private:
    std::vector<PriorSampleSet> m_sets;
};

/// The lights of the default prior in the module frame (cell [0, s]^3): a grid of point
/// lights inside the cell kept 10 % of the cell away from every surface, and for each open
/// side lights up to two cells beyond it (point lights and spots aimed through the
/// opening, including grazing ones from beside the opening). Deterministic.
std::vector<Light> interiorPriorLights(const PriorSettings& settings, double cellSize);
/// The index-th light (from 1) of the sequence beyond `side`: odd indices point lights, even
/// ones spots.
Light openingPriorLight(Side side, int index, double cellSize);

/// Direct irradiance (channel 0 of the light's intensity) at each module vertex from a light
/// in the module frame. A light outside the cell reaches a vertex only if the segment enters
/// the cell through an open side; inside, nothing occludes (a cell is convex).
Eigen::VectorXd moduleDirectIrradiance(const ModuleMesh& mesh, const Light& light);

/// The default prior of a module type: sets "interior" (interiorGrid^3 columns) and
/// "openings" (samplesPerOpenSide columns per open side, each lighting at least one vertex).
LightingPrior buildLightingPrior(const ModuleMesh& mesh, const PriorSettings& settings);

} // namespace mrt
