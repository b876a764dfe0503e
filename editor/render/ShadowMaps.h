#pragma once

#include "GpuImage.h"

#include "mrt/level/Level.h"

#include <glm/glm.hpp>
#include <vulkan/vulkan.h>

#include <array>
#include <functional>
#include <set>
#include <utility>
#include <vector>

namespace mrt::render {

class VulkanContext;

/// Cube shadow maps, one per light (six layers of a cube-compatible depth array). A light's
/// map is re-rendered only when the light moved or changed, or the layout changed in a cell
/// its light can reach (flood fill through open sides: walls are full height, so nothing
/// else can appear in its map).
class ShadowMaps {
public:
    ShadowMaps(const VulkanContext& context, int faceSize);
    /// Near plane of every cube face, metres (level.frag's visibility() relies on it).
    static constexpr float kNear = 0.05f;
    ~ShadowMaps();
    ShadowMaps(const ShadowMaps&) = delete;
    ShadowMaps& operator=(const ShadowMaps&) = delete;

    /// Decide which maps to redraw for `level`'s first kMaxLights lights. `changedCells` are
    /// the grid cells whose module changed since the last call (all of them when
    /// `layoutReset`, e.g. a new level). `farPlane` spans the level, metres.
    void update(const Level& level, const std::vector<std::pair<int, int>>& changedCells,
                bool layoutReset, float farPlane);
    /// Index ranges (first, count) to draw into one light's map.
    using DrawRanges = std::vector<std::pair<std::uint32_t, std::uint32_t>>;
    /// Record the depth passes of the lights marked dirty (outside any render pass), each
    /// drawing `ranges(light)`: the faces of the cells that light can reach (in a maze a
    /// small part of the level, so little depth overdraw).
    void record(VkCommandBuffer cmd, VkBuffer vertices, VkBuffer indices,
                const std::function<DrawRanges(int light)>& ranges);

    VkImageView view() const { return m_image.view(); }
    VkSampler sampler() const { return m_sampler; }
    /// True once after the image was (re)created: descriptors must point at the new view.
    bool takeImageChanged();
    /// Clip-from-world matrix of a light's cube face (0..5: +X -X +Y -Y +Z -Z).
    const glm::mat4& shadowFromWorld(int light, int face) const {
        return m_matrices[light * 6 + face];
    }
    /// Lights whose maps the last record() drew.
    int lastRendered() const { return m_lastRendered; }
    int faceSize() const { return m_faceSize; }
    /// Normal offset per metre of distance that keeps a surface out of its own shadow.
    float normalBias() const { return 1.5f * 2.0f / float(m_faceSize); }

private:
    void allocate(int lightCapacity);
    void destroyFramebuffers();

    const VulkanContext& m_context;
    int m_faceSize;
    int m_capacity = 0;
    GpuImage m_image;
    std::vector<VkImageView> m_layerViews;
    std::vector<VkFramebuffer> m_framebuffers;
    VkRenderPass m_renderPass = VK_NULL_HANDLE;
    VkPipelineLayout m_layout = VK_NULL_HANDLE;
    VkPipeline m_pipeline = VK_NULL_HANDLE;
    VkSampler m_sampler = VK_NULL_HANDLE;
    bool m_imageChanged = true;

    struct LightState {
        bool valid = false;
        glm::vec3 position{0};
        float farPlane = 0;
        std::set<std::pair<int, int>> reach; ///< cells the light can see into, and their neighbours
    };
    std::vector<LightState> m_state;
    std::vector<bool> m_dirty;
    std::vector<glm::mat4> m_matrices;
    int m_lightCount = 0;
    int m_lastRendered = 0;
};

} // namespace mrt::render
