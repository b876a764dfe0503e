#include "Overlay.h"

#include <algorithm>
#include <cmath>

namespace mrt::render {

glm::vec3 heatColor(float t) {
    static const glm::vec3 stops[5] = {{0.05f, 0.10f, 0.60f},
                                       {0.00f, 0.70f, 0.90f},
                                       {0.10f, 0.80f, 0.20f},
                                       {0.95f, 0.90f, 0.10f},
                                       {0.90f, 0.10f, 0.05f}};
    t = std::clamp(t, 0.0f, 1.0f) * 4.0f;
    const int i = std::min(3, static_cast<int>(t));
    const glm::vec3 linear = glm::mix(stops[i], stops[i + 1], t - float(i));
    // Match level.frag, which sRGB-encodes heat().
    glm::vec3 out;
    for (int k = 0; k < 3; ++k) {
        const float c = linear[k];
        out[k] = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
    }
    return out;
}

namespace {

void line(std::vector<ColorVertex>& out, const glm::vec3& a, const glm::vec3& b,
          const glm::vec4& c) {
    out.push_back({{a.x, a.y, a.z}, {c.r, c.g, c.b, c.a}});
    out.push_back({{b.x, b.y, b.z}, {c.r, c.g, c.b, c.a}});
}

void box(std::vector<ColorVertex>& out, const glm::vec3& lo, const glm::vec3& hi,
         const glm::vec4& c) {
    const glm::vec3 p[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, lo.y, hi.z},
                            {lo.x, lo.y, hi.z}, {lo.x, hi.y, lo.z}, {hi.x, hi.y, lo.z},
                            {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
    for (int i = 0; i < 4; ++i) {
        line(out, p[i], p[(i + 1) % 4], c);
        line(out, p[i + 4], p[(i + 1) % 4 + 4], c);
        line(out, p[i], p[i + 4], c);
    }
}

void quad(std::vector<ColorVertex>& out, float x0, float y0, float x1, float y1,
          const glm::vec3& c0, const glm::vec3& c1) {
    // Colour c0 at x0, c1 at x1 (a horizontal gradient).
    const ColorVertex a{{x0, y0, 0}, {c0.r, c0.g, c0.b, 1}}, b{{x1, y0, 0}, {c1.r, c1.g, c1.b, 1}},
        c{{x1, y1, 0}, {c1.r, c1.g, c1.b, 1}}, d{{x0, y1, 0}, {c0.r, c0.g, c0.b, 1}};
    out.insert(out.end(), {a, b, c, a, c, d});
}

} // namespace

OverlayGeometry buildOverlay(const RenderScene& scene) {
    OverlayGeometry o;
    const Level& level = *scene.level;
    const float s = static_cast<float>(level.cellSize);
    if (scene.showGrid) {
        // Grid on the ground around the level, one segment per cell edge; none under a cell
        // (its floor is there, and a line just below it would z-fight).
        int x0 = 0, x1 = 8, z0 = 0, z1 = 8;
        if (!level.cells.empty()) {
            x0 = z0 = 1 << 30;
            x1 = z1 = -(1 << 30);
            for (const Cell& c : level.cells) {
                x0 = std::min(x0, c.x), x1 = std::max(x1, c.x + 1);
                z0 = std::min(z0, c.z), z1 = std::max(z1, c.z + 1);
            }
        }
        x0 -= 4, z0 -= 4, x1 += 4, z1 += 4;
        const glm::vec4 color(0.35f, 0.37f, 0.42f, 1.0f);
        const float y = 0.0f;
        auto occupied = [&](int x, int z) { return level.findCell(x, z) >= 0; };
        for (int x = x0; x <= x1; ++x)
            for (int z = z0; z < z1; ++z)
                if (!occupied(x - 1, z) && !occupied(x, z))
                    line(o.depthLines, {x * s, y, z * s}, {x * s, y, (z + 1) * s}, color);
        for (int z = z0; z <= z1; ++z)
            for (int x = x0; x < x1; ++x)
                if (!occupied(x, z - 1) && !occupied(x, z))
                    line(o.depthLines, {x * s, y, z * s}, {(x + 1) * s, y, z * s}, color);
    }
    if (scene.showGizmos) {
        for (int i = 0; i < static_cast<int>(level.lights.size()); ++i) {
            const Light& l = level.lights[i];
            const glm::vec3 p(l.position.x, l.position.y, l.position.z);
            const float peak = float(std::max({l.intensity.x, l.intensity.y, l.intensity.z, 1e-6}));
            glm::vec4 c(float(l.intensity.x) / peak, float(l.intensity.y) / peak,
                        float(l.intensity.z) / peak, 1.0f);
            if (i == scene.selectedLight)
                c = glm::vec4(1.0f, 0.85f, 0.1f, 1.0f);
            const float r = 0.25f;
            line(o.frontLines, p - glm::vec3(r, 0, 0), p + glm::vec3(r, 0, 0), c);
            line(o.frontLines, p - glm::vec3(0, r, 0), p + glm::vec3(0, r, 0), c);
            line(o.frontLines, p - glm::vec3(0, 0, r), p + glm::vec3(0, 0, r), c);
            box(o.frontLines, p - glm::vec3(0.12f), p + glm::vec3(0.12f), c);
            // Drop line to the floor, so the height reads in a top-down view.
            line(o.frontLines, p, glm::vec3(p.x, 0.0f, p.z), glm::vec4(glm::vec3(c) * 0.6f, 1.0f));
            if (l.type == LightType::Spot) {
                const glm::vec3 d =
                    glm::normalize(glm::vec3(l.direction.x, l.direction.y, l.direction.z));
                const float len = 1.2f;
                const float radius = len * std::tan(glm::radians(float(l.outerAngle)));
                glm::vec3 u = glm::normalize(
                    glm::cross(d, std::abs(d.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0)));
                glm::vec3 v = glm::cross(d, u);
                glm::vec3 prev{};
                for (int k = 0; k <= 16; ++k) {
                    const float a = float(k) / 16.0f * 6.2831853f;
                    const glm::vec3 q = p + d * len + (u * std::cos(a) + v * std::sin(a)) * radius;
                    if (k > 0)
                        line(o.frontLines, prev, q, c);
                    if (k % 4 == 0)
                        line(o.frontLines, p, q, c);
                    prev = q;
                }
            }
        }
    }
    if (scene.showGizmos) {
        // Dynamic objects: three great circles per sphere, just outside the shaded sphere and
        // depth tested, so they outline its visible half without cutting across it.
        for (const Object& obj : level.objects) {
            const glm::vec3 c(obj.position.x, obj.position.y, obj.position.z);
            const float r = 1.02f * float(obj.radius);
            const glm::vec4 col(0.8f, 0.8f, 0.9f, 1.0f);
            for (int axis = 0; axis < 3; ++axis) {
                glm::vec3 prev{};
                for (int k = 0; k <= 24; ++k) {
                    const float a = float(k) / 24.0f * 6.2831853f;
                    glm::vec3 q = c;
                    q[(axis + 1) % 3] += r * std::cos(a);
                    q[(axis + 2) % 3] += r * std::sin(a);
                    if (k > 0)
                        line(o.depthLines, prev, q, col);
                    prev = q;
                }
            }
        }
    }
    if (scene.selectedCell >= 0 && scene.selectedCell < static_cast<int>(level.cells.size())) {
        const Cell& c = level.cells[scene.selectedCell];
        box(o.frontLines, {c.x * s + 0.02f, 0.02f, c.z * s + 0.02f},
            {(c.x + 1) * s - 0.02f, s - 0.02f, (c.z + 1) * s - 0.02f}, {1.0f, 0.6f, 0.1f, 1.0f});
    }
    o.frontLines.insert(o.frontLines.end(), scene.extraLines.begin(), scene.extraLines.end());
    if (scene.view == ViewMode::Error) {
        // Legend: a bar from 0 (left) to the error scale (right) at the bottom left.
        const int steps = 16;
        const float x0 = -0.95f, x1 = -0.35f, y0 = 0.86f, y1 = 0.92f;
        for (int k = 0; k < steps; ++k) {
            const float a = float(k) / steps, b = float(k + 1) / steps;
            quad(o.screenTris, x0 + (x1 - x0) * a, y0, x0 + (x1 - x0) * b, y1, heatColor(a),
                 heatColor(b));
        }
    }
    return o;
}

} // namespace mrt::render
