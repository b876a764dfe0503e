#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>

namespace mrt::render {

class VulkanContext;

/// What a GpuImage is for.
struct GpuImageInfo {
    VkFormat format = VK_FORMAT_R8G8B8A8_UNORM;
    std::uint32_t width = 1;
    std::uint32_t height = 1;
    std::uint32_t layers = 1;
    VkImageUsageFlags usage = 0;
    VkImageAspectFlags aspect = VK_IMAGE_ASPECT_COLOR_BIT;
    VkImageCreateFlags flags = 0; ///< e.g. VK_IMAGE_CREATE_CUBE_COMPATIBLE_BIT
    VkImageViewType viewType = VK_IMAGE_VIEW_TYPE_2D;
};

/// A device-local 2D image (or layered image) with one view over all its layers.
class GpuImage {
public:
    GpuImage() = default;
    GpuImage(const VulkanContext& context, const GpuImageInfo& info);
    ~GpuImage();
    GpuImage(GpuImage&& other) noexcept;
    GpuImage& operator=(GpuImage&& other) noexcept;
    GpuImage(const GpuImage&) = delete;
    GpuImage& operator=(const GpuImage&) = delete;

    VkImage image() const { return m_image; }
    VkImageView view() const { return m_view; }
    const GpuImageInfo& info() const { return m_info; }
    explicit operator bool() const { return m_image != VK_NULL_HANDLE; }
    /// A new view of one layer (for a framebuffer); the caller destroys it.
    VkImageView createLayerView(std::uint32_t layer) const;

private:
    void release();

    VkDevice m_device = VK_NULL_HANDLE;
    VkImage m_image = VK_NULL_HANDLE;
    VkDeviceMemory m_memory = VK_NULL_HANDLE;
    VkImageView m_view = VK_NULL_HANDLE;
    GpuImageInfo m_info;
};

/// Record a layout transition of all layers and mips of an image.
void transitionImage(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect,
                     std::uint32_t layers, VkImageLayout from, VkImageLayout to,
                     VkPipelineStageFlags srcStage, VkAccessFlags srcAccess,
                     VkPipelineStageFlags dstStage, VkAccessFlags dstAccess);

} // namespace mrt::render
