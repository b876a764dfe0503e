#include "OffscreenTarget.h"

#include "Renderer.h"
#include "VkCheck.h"
#include "VulkanContext.h"

#include <cstring>

namespace mrt::render {

OffscreenTarget::OffscreenTarget(const VulkanContext& context, std::uint32_t width,
                                 std::uint32_t height)
    : m_context(context), m_width(width), m_height(height) {
    m_renderPass =
        Renderer::createRenderPass(context, kColorFormat, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
    GpuImageInfo color;
    color.format = kColorFormat;
    color.width = width;
    color.height = height;
    color.usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    m_color = GpuImage(context, color);
    GpuImageInfo depth = color;
    depth.format = Renderer::kDepthFormat;
    depth.usage = VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT;
    depth.aspect = VK_IMAGE_ASPECT_DEPTH_BIT;
    m_depth = GpuImage(context, depth);
    VkImageView views[2] = {m_color.view(), m_depth.view()};
    VkFramebufferCreateInfo fi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    fi.renderPass = m_renderPass;
    fi.attachmentCount = 2;
    fi.pAttachments = views;
    fi.width = width;
    fi.height = height;
    fi.layers = 1;
    MRT_VK_CHECK(vkCreateFramebuffer(context.device(), &fi, nullptr, &m_framebuffer));
    m_readback =
        GpuBuffer(context, VkDeviceSize(width) * height * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = context.commandPool();
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    MRT_VK_CHECK(vkAllocateCommandBuffers(context.device(), &ai, &m_cmd));
    VkFenceCreateInfo fence{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    MRT_VK_CHECK(vkCreateFence(context.device(), &fence, nullptr, &m_fence));
}

OffscreenTarget::~OffscreenTarget() {
    VkDevice device = m_context.device();
    vkDeviceWaitIdle(device);
    vkDestroyFence(device, m_fence, nullptr);
    vkFreeCommandBuffers(device, m_context.commandPool(), 1, &m_cmd);
    vkDestroyFramebuffer(device, m_framebuffer, nullptr);
    vkDestroyRenderPass(device, m_renderPass, nullptr);
}

std::vector<std::uint8_t> OffscreenTarget::render(Renderer& renderer, const RenderScene& scene) {
    renderer.prepare(scene, extent());
    MRT_VK_CHECK(vkResetCommandBuffer(m_cmd, 0));
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    MRT_VK_CHECK(vkBeginCommandBuffer(m_cmd, &begin));
    renderer.record(m_cmd, m_framebuffer, extent());
    // The render pass leaves the colour image in TRANSFER_SRC_OPTIMAL.
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {m_width, m_height, 1};
    vkCmdCopyImageToBuffer(m_cmd, m_color.image(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                           m_readback.buffer(), 1, &copy);
    VkBufferMemoryBarrier host{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
    host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    host.srcQueueFamilyIndex = host.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    host.buffer = m_readback.buffer();
    host.size = VK_WHOLE_SIZE;
    vkCmdPipelineBarrier(m_cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0,
                         nullptr, 1, &host, 0, nullptr);
    MRT_VK_CHECK(vkEndCommandBuffer(m_cmd));
    VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &m_cmd;
    MRT_VK_CHECK(vkResetFences(m_context.device(), 1, &m_fence));
    MRT_VK_CHECK(vkQueueSubmit(m_context.queue(), 1, &submit, m_fence));
    MRT_VK_CHECK(vkWaitForFences(m_context.device(), 1, &m_fence, VK_TRUE, UINT64_MAX));
    std::vector<std::uint8_t> pixels(std::size_t(m_width) * m_height * 4);
    std::memcpy(pixels.data(), m_readback.mapped(), pixels.size());
    return pixels;
}

} // namespace mrt::render
