#pragma once

#include "GpuImage.h"

#include <vulkan/vulkan.h>

#include <functional>
#include <vector>

namespace mrt::render {

class Renderer;
class VulkanContext;
struct RenderScene;

/// The window's swapchain as a render target: the same Renderer::record as offscreen, into
/// the acquired image, then present. One frame in flight (lavapipe renders on the CPU, so
/// overlapping frames would only compete for the same cores).
class SwapchainTarget {
public:
    /// `framebufferSize` returns the window's framebuffer size in pixels.
    SwapchainTarget(const VulkanContext& context, std::function<VkExtent2D()> framebufferSize);
    ~SwapchainTarget();
    SwapchainTarget(const SwapchainTarget&) = delete;
    SwapchainTarget& operator=(const SwapchainTarget&) = delete;

    VkRenderPass renderPass() const { return m_renderPass; }
    VkExtent2D extent() const { return m_extent; }
    std::uint32_t imageCount() const { return static_cast<std::uint32_t>(m_images.size()); }
    VkFormat format() const { return m_format; }

    /// Wait for the previous frame, prepare and record `scene` (plus `extra` draws inside the
    /// main pass), submit and present. False when the swapchain had to be rebuilt (window
    /// resized or minimized) and nothing was shown.
    bool drawFrame(Renderer& renderer, const RenderScene& scene,
                   const std::function<void(VkCommandBuffer)>& extra);
    /// Wait until the last submitted frame is done.
    void waitIdle();

private:
    void create();
    void destroy();

    const VulkanContext& m_context;
    std::function<VkExtent2D()> m_framebufferSize;
    VkSwapchainKHR m_swapchain = VK_NULL_HANDLE;
    VkFormat m_format = VK_FORMAT_B8G8R8A8_UNORM;
    VkExtent2D m_extent{0, 0};
    VkRenderPass m_renderPass = VK_NULL_HANDLE;
    std::vector<VkImage> m_images;
    std::vector<VkImageView> m_views;
    std::vector<VkFramebuffer> m_framebuffers;
    GpuImage m_depth;
    VkCommandBuffer m_cmd = VK_NULL_HANDLE;
    VkFence m_fence = VK_NULL_HANDLE;
    VkSemaphore m_acquired = VK_NULL_HANDLE;
    std::vector<VkSemaphore> m_rendered; ///< one per swapchain image
};

} // namespace mrt::render
