#include "GpuImage.h"

#include "VkCheck.h"
#include "VulkanContext.h"

#include <utility>

namespace mrt::render {

GpuImage::GpuImage(const VulkanContext& context, const GpuImageInfo& info)
    : m_device(context.device()), m_info(info) {
    VkImageCreateInfo ci{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    ci.flags = info.flags;
    ci.imageType = VK_IMAGE_TYPE_2D;
    ci.format = info.format;
    ci.extent = {info.width, info.height, 1};
    ci.mipLevels = 1;
    ci.arrayLayers = info.layers;
    ci.samples = VK_SAMPLE_COUNT_1_BIT;
    ci.tiling = VK_IMAGE_TILING_OPTIMAL;
    ci.usage = info.usage;
    ci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    ci.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    MRT_VK_CHECK(vkCreateImage(m_device, &ci, nullptr, &m_image));
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(m_device, m_image, &req);
    VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex =
        context.memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    MRT_VK_CHECK(vkAllocateMemory(m_device, &alloc, nullptr, &m_memory));
    MRT_VK_CHECK(vkBindImageMemory(m_device, m_image, m_memory, 0));
    VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vi.image = m_image;
    vi.viewType = info.viewType;
    vi.format = info.format;
    vi.subresourceRange = {info.aspect, 0, 1, 0, info.layers};
    MRT_VK_CHECK(vkCreateImageView(m_device, &vi, nullptr, &m_view));
}

GpuImage::~GpuImage() {
    release();
}

GpuImage::GpuImage(GpuImage&& other) noexcept {
    *this = std::move(other);
}

GpuImage& GpuImage::operator=(GpuImage&& other) noexcept {
    if (this != &other) {
        release();
        std::swap(m_device, other.m_device);
        std::swap(m_image, other.m_image);
        std::swap(m_memory, other.m_memory);
        std::swap(m_view, other.m_view);
        std::swap(m_info, other.m_info);
    }
    return *this;
}

VkImageView GpuImage::createLayerView(std::uint32_t layer) const {
    VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vi.image = m_image;
    vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vi.format = m_info.format;
    vi.subresourceRange = {m_info.aspect, 0, 1, layer, 1};
    VkImageView view;
    MRT_VK_CHECK(vkCreateImageView(m_device, &vi, nullptr, &view));
    return view;
}

void GpuImage::release() {
    if (m_image) {
        vkDestroyImageView(m_device, m_view, nullptr);
        vkDestroyImage(m_device, m_image, nullptr);
        vkFreeMemory(m_device, m_memory, nullptr);
    }
    m_image = VK_NULL_HANDLE;
    m_view = VK_NULL_HANDLE;
    m_memory = VK_NULL_HANDLE;
}

void transitionImage(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect,
                     std::uint32_t layers, VkImageLayout from, VkImageLayout to,
                     VkPipelineStageFlags srcStage, VkAccessFlags srcAccess,
                     VkPipelineStageFlags dstStage, VkAccessFlags dstAccess) {
    VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    b.srcAccessMask = srcAccess;
    b.dstAccessMask = dstAccess;
    b.oldLayout = from;
    b.newLayout = to;
    b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {aspect, 0, 1, 0, layers};
    vkCmdPipelineBarrier(cmd, srcStage, dstStage, 0, 0, nullptr, 0, nullptr, 1, &b);
}

} // namespace mrt::render
