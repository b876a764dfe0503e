#pragma once

#include "GpuBuffer.h"
#include "GpuImage.h"

#include <vulkan/vulkan.h>

#include <cstdint>
#include <vector>

namespace mrt::render {

class Renderer;
class VulkanContext;
struct RenderScene;

/// An offscreen framebuffer (RGBA8, sRGB-encoded by the shader) that frames are read back
/// from: what `mrt render` and the render tests draw into.
class OffscreenTarget {
public:
    OffscreenTarget(const VulkanContext& context, std::uint32_t width, std::uint32_t height);
    ~OffscreenTarget();
    OffscreenTarget(const OffscreenTarget&) = delete;
    OffscreenTarget& operator=(const OffscreenTarget&) = delete;

    VkRenderPass renderPass() const { return m_renderPass; }
    VkExtent2D extent() const { return {m_width, m_height}; }
    /// Prepare, record and submit one frame of `scene`, wait, and return its pixels
    /// (RGBA8, rows top to bottom).
    std::vector<std::uint8_t> render(Renderer& renderer, const RenderScene& scene);

    static constexpr VkFormat kColorFormat = VK_FORMAT_R8G8B8A8_UNORM;

private:
    const VulkanContext& m_context;
    std::uint32_t m_width, m_height;
    VkRenderPass m_renderPass = VK_NULL_HANDLE;
    GpuImage m_color, m_depth;
    VkFramebuffer m_framebuffer = VK_NULL_HANDLE;
    GpuBuffer m_readback;
    VkCommandBuffer m_cmd = VK_NULL_HANDLE;
    VkFence m_fence = VK_NULL_HANDLE;
};

} // namespace mrt::render
