#include "Camera.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>

namespace mrt::render {

glm::mat4 Camera::viewFromWorld() const {
    glm::vec3 dir = m_target - m_position;
    // Keep lookAt well defined when looking straight down.
    glm::vec3 up =
        std::abs(glm::normalize(dir).y) > 0.999f ? glm::vec3(0, 0, -1) : glm::vec3(0, 1, 0);
    return glm::lookAt(m_position, m_target, up);
}

glm::mat4 Camera::clipFromView(float aspect) const {
    glm::mat4 p = glm::perspective(m_fovY, aspect, m_near, m_far);
    p[1][1] *= -1.0f; // Vulkan framebuffer y points down
    return p;
}

void Camera::frame(const glm::vec3& lo, const glm::vec3& hi, float aspect) {
    const glm::vec3 center = 0.5f * (lo + hi);
    const float radius = std::max(0.5f * glm::length(hi - lo), 1.0f);
    const float elevation = glm::radians(55.0f), azimuth = glm::radians(25.0f);
    const glm::vec3 dir(std::sin(azimuth) * std::cos(elevation), std::sin(elevation),
                        std::cos(azimuth) * std::cos(elevation));
    const float halfFov =
        0.5f * std::min(m_fovY, 2.0f * std::atan(std::tan(0.5f * m_fovY) * aspect));
    const float distance = radius / std::sin(halfFov) * 1.02f;
    m_target = center;
    m_position = center + dir * distance;
}

void Camera::orbit(float yaw, float pitch) {
    glm::vec3 offset = m_position - m_target;
    const float r = glm::length(offset);
    if (r <= 0)
        return;
    float az = std::atan2(offset.x, offset.z) - yaw;
    float el = std::asin(std::clamp(offset.y / r, -1.0f, 1.0f)) + pitch;
    el = std::clamp(el, glm::radians(-89.0f), glm::radians(89.5f));
    m_position = m_target + r * glm::vec3(std::sin(az) * std::cos(el), std::sin(el),
                                          std::cos(az) * std::cos(el));
}

void Camera::pan(float dx, float dy) {
    const glm::vec3 forward = glm::normalize(m_target - m_position);
    const glm::vec3 right = glm::normalize(glm::cross(forward, glm::vec3(0, 1, 0)));
    const glm::vec3 up = glm::cross(right, forward);
    const float scale = 2.0f * glm::length(m_target - m_position) * std::tan(0.5f * m_fovY);
    const glm::vec3 delta = (-dx * right + -dy * up) * scale;
    m_position += delta;
    m_target += delta;
}

void Camera::zoom(float factor) {
    const glm::vec3 offset = m_position - m_target;
    const float r = std::clamp(glm::length(offset) * factor, 0.2f, 800.0f);
    m_position = m_target + glm::normalize(offset) * r;
}

void Camera::look(float yaw, float pitch) {
    // Orbit the target about the eye.
    const glm::vec3 offset = m_target - m_position;
    const float r = glm::length(offset);
    float az = std::atan2(offset.x, offset.z) - yaw;
    float el = std::asin(std::clamp(offset.y / r, -1.0f, 1.0f)) - pitch;
    el = std::clamp(el, glm::radians(-89.0f), glm::radians(89.0f));
    m_target = m_position + r * glm::vec3(std::sin(az) * std::cos(el), std::sin(el),
                                          std::cos(az) * std::cos(el));
}

void Camera::fly(float forward, float right, float up) {
    const glm::vec3 f = glm::normalize(m_target - m_position);
    const glm::vec3 r = glm::normalize(glm::cross(f, glm::vec3(0, 1, 0)));
    const glm::vec3 delta = f * forward + r * right + glm::vec3(0, 1, 0) * up;
    m_position += delta;
    m_target += delta;
}

std::optional<glm::vec2> Camera::project(const glm::vec3& world, int width, int height) const {
    const glm::vec4 clip = clipFromWorld(float(width) / float(height)) * glm::vec4(world, 1.0f);
    if (clip.w <= 1e-6f)
        return std::nullopt;
    const glm::vec2 ndc(clip.x / clip.w, clip.y / clip.w);
    return glm::vec2((ndc.x * 0.5f + 0.5f) * width, (ndc.y * 0.5f + 0.5f) * height);
}

void Camera::rayThrough(float px, float py, int width, int height, glm::vec3& origin,
                        glm::vec3& direction) const {
    const glm::mat4 inv = glm::inverse(clipFromWorld(float(width) / float(height)));
    const float x = 2.0f * px / width - 1.0f, y = 2.0f * py / height - 1.0f;
    glm::vec4 a = inv * glm::vec4(x, y, 0.0f, 1.0f);
    glm::vec4 b = inv * glm::vec4(x, y, 1.0f, 1.0f);
    a /= a.w;
    b /= b.w;
    origin = glm::vec3(a);
    direction = glm::normalize(glm::vec3(b - a));
}

} // namespace mrt::render
