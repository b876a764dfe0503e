#pragma once

#include <glm/glm.hpp>

#include <optional>

namespace mrt::render {

/// A perspective camera looking from `position` at `target` (+Y up), with the orbit / pan /
/// zoom / fly moves of Blender-style editors. Vulkan conventions: depth 0..1, y down in
/// framebuffer space.
class Camera {
public:
    Camera() = default;
    Camera(const glm::vec3& position, const glm::vec3& target)
        : m_position(position), m_target(target) {}

    const glm::vec3& position() const { return m_position; }
    const glm::vec3& target() const { return m_target; }
    void setPosition(const glm::vec3& p) { m_position = p; }
    void setTarget(const glm::vec3& t) { m_target = t; }
    /// Vertical field of view, radians.
    float fovY() const { return m_fovY; }
    void setFovY(float radians) { m_fovY = radians; }

    glm::mat4 viewFromWorld() const;
    glm::mat4 clipFromView(float aspect) const;
    glm::mat4 clipFromWorld(float aspect) const { return clipFromView(aspect) * viewFromWorld(); }

    /// Look at the box [lo, hi] from above at an angle (the default view of a level).
    void frame(const glm::vec3& lo, const glm::vec3& hi, float aspect);
    /// Orbit around the target: yaw about +Y and pitch, radians.
    void orbit(float yaw, float pitch);
    /// Move position and target together by a fraction of the view height (dx right, dy up).
    void pan(float dx, float dy);
    /// Move towards the target: factor < 1 zooms in.
    void zoom(float factor);
    /// Turn the view direction about the eye (fly mode), radians.
    void look(float yaw, float pitch);
    /// Move the eye and target along the view axes (fly mode), metres.
    void fly(float forward, float right, float up);

    /// Pixel coordinates (origin top-left) of a world point, or empty behind the camera.
    std::optional<glm::vec2> project(const glm::vec3& world, int width, int height) const;
    /// World-space ray (origin, unit direction) through a pixel.
    void rayThrough(float px, float py, int width, int height, glm::vec3& origin,
                    glm::vec3& direction) const;

private:
    glm::vec3 m_position{0, 10, 10};
    glm::vec3 m_target{0, 0, 0};
    float m_fovY = glm::radians(50.0f);
    float m_near = 0.05f;
    float m_far = 1000.0f;
};

} // namespace mrt::render
