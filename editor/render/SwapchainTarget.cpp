#include "SwapchainTarget.h"

#include "Renderer.h"
#include "VkCheck.h"
#include "VulkanContext.h"

#include <algorithm>

namespace mrt::render {

SwapchainTarget::SwapchainTarget(const VulkanContext& context,
                                 std::function<VkExtent2D()> framebufferSize)
    : m_context(context), m_framebufferSize(std::move(framebufferSize)) {
    // A UNORM format: level.frag encodes sRGB itself, and ImGui's colours are meant unencoded.
    std::uint32_t count = 0;
    MRT_VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(context.physicalDevice(), context.surface(),
                                                      &count, nullptr));
    std::vector<VkSurfaceFormatKHR> formats(count);
    MRT_VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(context.physicalDevice(), context.surface(),
                                                      &count, formats.data()));
    m_format = formats.empty() ? VK_FORMAT_B8G8R8A8_UNORM : formats[0].format;
    for (const auto& f : formats)
        if (f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) {
            m_format = f.format;
            break;
        }
    m_renderPass = Renderer::createRenderPass(context, m_format, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR);
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = context.commandPool();
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    MRT_VK_CHECK(vkAllocateCommandBuffers(context.device(), &ai, &m_cmd));
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    fi.flags = VK_FENCE_CREATE_SIGNALED_BIT;
    MRT_VK_CHECK(vkCreateFence(context.device(), &fi, nullptr, &m_fence));
    VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    MRT_VK_CHECK(vkCreateSemaphore(context.device(), &si, nullptr, &m_acquired));
    create();
}

SwapchainTarget::~SwapchainTarget() {
    VkDevice device = m_context.device();
    vkDeviceWaitIdle(device);
    destroy();
    vkDestroySemaphore(device, m_acquired, nullptr);
    vkDestroyFence(device, m_fence, nullptr);
    vkFreeCommandBuffers(device, m_context.commandPool(), 1, &m_cmd);
    vkDestroyRenderPass(device, m_renderPass, nullptr);
}

void SwapchainTarget::create() {
    VkDevice device = m_context.device();
    VkSurfaceCapabilitiesKHR caps;
    MRT_VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(m_context.physicalDevice(),
                                                           m_context.surface(), &caps));
    VkExtent2D want = m_framebufferSize();
    if (caps.currentExtent.width != 0xFFFFFFFFu)
        want = caps.currentExtent;
    want.width = std::clamp(want.width, caps.minImageExtent.width, caps.maxImageExtent.width);
    want.height = std::clamp(want.height, caps.minImageExtent.height, caps.maxImageExtent.height);
    m_extent = want;
    if (m_extent.width == 0 || m_extent.height == 0)
        return;
    std::uint32_t images = std::max(2u, caps.minImageCount);
    if (caps.maxImageCount > 0)
        images = std::min(images, caps.maxImageCount);
    VkSwapchainCreateInfoKHR ci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    ci.surface = m_context.surface();
    ci.minImageCount = images;
    ci.imageFormat = m_format;
    ci.imageColorSpace = VK_COLOR_SPACE_SRGB_NONLINEAR_KHR;
    ci.imageExtent = m_extent;
    ci.imageArrayLayers = 1;
    ci.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    ci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    ci.preTransform = caps.currentTransform;
    ci.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    // Immediate when available: the benchmark measures frames, not the display's refresh.
    std::uint32_t modeCount = 0;
    MRT_VK_CHECK(vkGetPhysicalDeviceSurfacePresentModesKHR(
        m_context.physicalDevice(), m_context.surface(), &modeCount, nullptr));
    std::vector<VkPresentModeKHR> modes(modeCount);
    MRT_VK_CHECK(vkGetPhysicalDeviceSurfacePresentModesKHR(
        m_context.physicalDevice(), m_context.surface(), &modeCount, modes.data()));
    ci.presentMode = VK_PRESENT_MODE_FIFO_KHR;
    for (VkPresentModeKHR m : modes)
        if (m == VK_PRESENT_MODE_IMMEDIATE_KHR || m == VK_PRESENT_MODE_MAILBOX_KHR)
            ci.presentMode = m;
    ci.clipped = VK_TRUE;
    MRT_VK_CHECK(vkCreateSwapchainKHR(device, &ci, nullptr, &m_swapchain));
    std::uint32_t count = 0;
    MRT_VK_CHECK(vkGetSwapchainImagesKHR(device, m_swapchain, &count, nullptr));
    m_images.resize(count);
    MRT_VK_CHECK(vkGetSwapchainImagesKHR(device, m_swapchain, &count, m_images.data()));
    GpuImageInfo depth;
    depth.format = Renderer::kDepthFormat;
    depth.width = m_extent.width;
    depth.height = m_extent.height;
    depth.usage = VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT;
    depth.aspect = VK_IMAGE_ASPECT_DEPTH_BIT;
    m_depth = GpuImage(m_context, depth);
    VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    for (VkImage image : m_images) {
        VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        vi.image = image;
        vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
        vi.format = m_format;
        vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        VkImageView view;
        MRT_VK_CHECK(vkCreateImageView(device, &vi, nullptr, &view));
        m_views.push_back(view);
        VkImageView attachments[2] = {view, m_depth.view()};
        VkFramebufferCreateInfo fi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
        fi.renderPass = m_renderPass;
        fi.attachmentCount = 2;
        fi.pAttachments = attachments;
        fi.width = m_extent.width;
        fi.height = m_extent.height;
        fi.layers = 1;
        VkFramebuffer fb;
        MRT_VK_CHECK(vkCreateFramebuffer(device, &fi, nullptr, &fb));
        m_framebuffers.push_back(fb);
        VkSemaphore sem;
        MRT_VK_CHECK(vkCreateSemaphore(device, &si, nullptr, &sem));
        m_rendered.push_back(sem);
    }
}

void SwapchainTarget::destroy() {
    VkDevice device = m_context.device();
    for (VkFramebuffer fb : m_framebuffers)
        vkDestroyFramebuffer(device, fb, nullptr);
    for (VkImageView v : m_views)
        vkDestroyImageView(device, v, nullptr);
    for (VkSemaphore s : m_rendered)
        vkDestroySemaphore(device, s, nullptr);
    m_framebuffers.clear();
    m_views.clear();
    m_rendered.clear();
    m_images.clear();
    m_depth = GpuImage();
    if (m_swapchain)
        vkDestroySwapchainKHR(device, m_swapchain, nullptr);
    m_swapchain = VK_NULL_HANDLE;
}

void SwapchainTarget::waitIdle() {
    MRT_VK_CHECK(vkWaitForFences(m_context.device(), 1, &m_fence, VK_TRUE, UINT64_MAX));
}

bool SwapchainTarget::drawFrame(Renderer& renderer, const RenderScene& scene,
                                const std::function<void(VkCommandBuffer)>& extra) {
    VkDevice device = m_context.device();
    waitIdle();
    const VkExtent2D size = m_framebufferSize();
    if (!m_swapchain || size.width != m_extent.width || size.height != m_extent.height) {
        vkDeviceWaitIdle(device);
        destroy();
        create();
        if (!m_swapchain)
            return false;
    }
    std::uint32_t index = 0;
    VkResult acquired =
        vkAcquireNextImageKHR(device, m_swapchain, UINT64_MAX, m_acquired, VK_NULL_HANDLE, &index);
    if (acquired == VK_ERROR_OUT_OF_DATE_KHR) {
        vkDeviceWaitIdle(device);
        destroy();
        create();
        return false;
    }
    if (acquired != VK_SUBOPTIMAL_KHR)
        MRT_VK_CHECK(acquired);

    renderer.prepare(scene, m_extent);
    MRT_VK_CHECK(vkResetFences(device, 1, &m_fence));
    MRT_VK_CHECK(vkResetCommandBuffer(m_cmd, 0));
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    MRT_VK_CHECK(vkBeginCommandBuffer(m_cmd, &begin));
    renderer.record(m_cmd, m_framebuffers[index], m_extent, extra);
    MRT_VK_CHECK(vkEndCommandBuffer(m_cmd));
    const VkPipelineStageFlags wait = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.waitSemaphoreCount = 1;
    submit.pWaitSemaphores = &m_acquired;
    submit.pWaitDstStageMask = &wait;
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &m_cmd;
    submit.signalSemaphoreCount = 1;
    submit.pSignalSemaphores = &m_rendered[index];
    MRT_VK_CHECK(vkQueueSubmit(m_context.queue(), 1, &submit, m_fence));
    VkPresentInfoKHR present{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    present.waitSemaphoreCount = 1;
    present.pWaitSemaphores = &m_rendered[index];
    present.swapchainCount = 1;
    present.pSwapchains = &m_swapchain;
    present.pImageIndices = &index;
    const VkResult presented = vkQueuePresentKHR(m_context.queue(), &present);
    if (presented != VK_ERROR_OUT_OF_DATE_KHR && presented != VK_SUBOPTIMAL_KHR)
        MRT_VK_CHECK(presented);
    return true;
}

} // namespace mrt::render
