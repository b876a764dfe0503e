#include "ShadowMaps.h"

#include "EmbeddedShaders.h"
#include "GpuTypes.h"
#include "VkCheck.h"
#include "VulkanContext.h"

#include "mrt/geometry/LevelGrid.h"
#include "mrt/util/Check.h"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <deque>

namespace mrt::render {

namespace {

constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

/// Cells reachable from the light's cell through passable sides, plus their neighbours
/// (whose walls bound what the light sees). Empty optional-like flag when outside the level.
std::set<std::pair<int, int>> reachFrom(const Level& level, const LevelGrid& grid,
                                        const glm::vec3& p, bool& inside) {
    std::set<std::pair<int, int>> reach;
    const int cx = static_cast<int>(std::floor(p.x / level.cellSize));
    const int cz = static_cast<int>(std::floor(p.z / level.cellSize));
    const int start = grid.cellAt(cx, cz);
    inside = start >= 0 && p.y >= 0 && p.y <= level.cellSize;
    if (!inside)
        return reach;
    std::vector<bool> seen(grid.cellCount(), false);
    std::deque<int> queue{start};
    seen[start] = true;
    while (!queue.empty()) {
        const int c = queue.front();
        queue.pop_front();
        const int x = grid.cellX(c), z = grid.cellZ(c);
        reach.insert({x, z});
        for (Side s : kAllSides) {
            const auto step = sideStep(s);
            reach.insert({x + step[0], z + step[1]});
            if (!grid.passable(c, s))
                continue;
            const int nb = grid.neighbour(c, s);
            if (nb >= 0 && !seen[nb]) {
                seen[nb] = true;
                queue.push_back(nb);
            }
        }
    }
    return reach;
}

} // namespace

ShadowMaps::ShadowMaps(const VulkanContext& context, int faceSize)
    : m_context(context), m_faceSize(faceSize) {
    VkDevice device = context.device();
    VkAttachmentDescription depth{};
    depth.format = kDepthFormat;
    depth.samples = VK_SAMPLE_COUNT_1_BIT;
    depth.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    depth.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    depth.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    depth.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    depth.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    depth.finalLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    VkSubpassDescription subpass{};
    subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    subpass.pDepthStencilAttachment = &ref;
    VkSubpassDependency deps[2]{};
    deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
    deps[0].dstSubpass = 0;
    deps[0].srcStageMask = VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT;
    deps[0].dstStageMask = VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT;
    deps[0].srcAccessMask = VK_ACCESS_SHADER_READ_BIT;
    deps[0].dstAccessMask = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    deps[1].srcSubpass = 0;
    deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
    deps[1].srcStageMask = VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
    deps[1].dstStageMask = VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT;
    deps[1].srcAccessMask = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    deps[1].dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
    VkRenderPassCreateInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    rp.attachmentCount = 1;
    rp.pAttachments = &depth;
    rp.subpassCount = 1;
    rp.pSubpasses = &subpass;
    rp.dependencyCount = 2;
    rp.pDependencies = deps;
    MRT_VK_CHECK(vkCreateRenderPass(device, &rp, nullptr, &m_renderPass));

    VkPushConstantRange push{VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(glm::mat4)};
    VkPipelineLayoutCreateInfo li{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    li.pushConstantRangeCount = 1;
    li.pPushConstantRanges = &push;
    MRT_VK_CHECK(vkCreatePipelineLayout(device, &li, nullptr, &m_layout));

    const ShaderCode code = embeddedShader("shadow.vert");
    MRT_CHECK(code.bytes > 0, "shadow.vert is not embedded");
    VkShaderModuleCreateInfo smi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    smi.codeSize = code.bytes;
    smi.pCode = code.words;
    VkShaderModule module;
    MRT_VK_CHECK(vkCreateShaderModule(device, &smi, nullptr, &module));
    VkPipelineShaderStageCreateInfo stage{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    stage.stage = VK_SHADER_STAGE_VERTEX_BIT;
    stage.module = module;
    stage.pName = "main";
    VkVertexInputBindingDescription binding{0, sizeof(FaceVertex), VK_VERTEX_INPUT_RATE_VERTEX};
    VkVertexInputAttributeDescription attr{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0};
    VkPipelineVertexInputStateCreateInfo vi{
        VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vi.vertexBindingDescriptionCount = 1;
    vi.pVertexBindingDescriptions = &binding;
    vi.vertexAttributeDescriptionCount = 1;
    vi.pVertexAttributeDescriptions = &attr;
    VkPipelineInputAssemblyStateCreateInfo ia{
        VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    vp.viewportCount = 1;
    vp.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo rs{
        VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    rs.polygonMode = VK_POLYGON_MODE_FILL;
    rs.cullMode = VK_CULL_MODE_NONE; // both sides of a wall block light
    rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    rs.depthBiasEnable = VK_TRUE;
    rs.depthBiasConstantFactor = 1.0f;
    rs.depthBiasSlopeFactor = 1.5f;
    rs.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo ms{
        VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo ds{
        VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    ds.depthTestEnable = VK_TRUE;
    ds.depthWriteEnable = VK_TRUE;
    ds.depthCompareOp = VK_COMPARE_OP_LESS;
    VkPipelineColorBlendStateCreateInfo cb{
        VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    const VkDynamicState dyn[2] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dy{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dy.dynamicStateCount = 2;
    dy.pDynamicStates = dyn;
    VkGraphicsPipelineCreateInfo pi{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    pi.stageCount = 1;
    pi.pStages = &stage;
    pi.pVertexInputState = &vi;
    pi.pInputAssemblyState = &ia;
    pi.pViewportState = &vp;
    pi.pRasterizationState = &rs;
    pi.pMultisampleState = &ms;
    pi.pDepthStencilState = &ds;
    pi.pColorBlendState = &cb;
    pi.pDynamicState = &dy;
    pi.layout = m_layout;
    pi.renderPass = m_renderPass;
    MRT_VK_CHECK(vkCreateGraphicsPipelines(device, VK_NULL_HANDLE, 1, &pi, nullptr, &m_pipeline));
    vkDestroyShaderModule(device, module, nullptr);

    // Hardware 2x2 PCF where the format allows linear filtering of depth.
    VkFormatProperties fp;
    vkGetPhysicalDeviceFormatProperties(context.physicalDevice(), kDepthFormat, &fp);
    const bool linear =
        fp.optimalTilingFeatures & VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT;
    VkSamplerCreateInfo si{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    si.magFilter = si.minFilter = linear ? VK_FILTER_LINEAR : VK_FILTER_NEAREST;
    si.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    si.addressModeU = si.addressModeV = si.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    si.compareEnable = VK_TRUE;
    si.compareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
    si.maxLod = 0.0f;
    si.borderColor = VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE;
    MRT_VK_CHECK(vkCreateSampler(device, &si, nullptr, &m_sampler));

    m_matrices.assign(kMaxLights * 6, glm::mat4(1.0f));
    m_state.resize(kMaxLights);
    m_dirty.assign(kMaxLights, true);
    allocate(1);
}

ShadowMaps::~ShadowMaps() {
    VkDevice device = m_context.device();
    destroyFramebuffers();
    vkDestroySampler(device, m_sampler, nullptr);
    vkDestroyPipeline(device, m_pipeline, nullptr);
    vkDestroyPipelineLayout(device, m_layout, nullptr);
    vkDestroyRenderPass(device, m_renderPass, nullptr);
}

void ShadowMaps::destroyFramebuffers() {
    VkDevice device = m_context.device();
    for (VkFramebuffer fb : m_framebuffers)
        vkDestroyFramebuffer(device, fb, nullptr);
    for (VkImageView v : m_layerViews)
        vkDestroyImageView(device, v, nullptr);
    m_framebuffers.clear();
    m_layerViews.clear();
}

void ShadowMaps::allocate(int lightCapacity) {
    destroyFramebuffers();
    m_capacity = lightCapacity;
    GpuImageInfo info;
    info.format = kDepthFormat;
    info.width = info.height = static_cast<std::uint32_t>(m_faceSize);
    info.layers = static_cast<std::uint32_t>(6 * lightCapacity);
    info.usage = VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT |
                 VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    info.aspect = VK_IMAGE_ASPECT_DEPTH_BIT;
    info.flags = VK_IMAGE_CREATE_CUBE_COMPATIBLE_BIT;
    info.viewType = VK_IMAGE_VIEW_TYPE_2D_ARRAY;
    m_image = GpuImage(m_context, info);
    for (std::uint32_t layer = 0; layer < info.layers; ++layer) {
        VkImageView view = m_image.createLayerView(layer);
        VkFramebufferCreateInfo fi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
        fi.renderPass = m_renderPass;
        fi.attachmentCount = 1;
        fi.pAttachments = &view;
        fi.width = fi.height = static_cast<std::uint32_t>(m_faceSize);
        fi.layers = 1;
        VkFramebuffer fb;
        MRT_VK_CHECK(vkCreateFramebuffer(m_context.device(), &fi, nullptr, &fb));
        m_layerViews.push_back(view);
        m_framebuffers.push_back(fb);
    }
    // Every layer is readable from the start (unused ones too: the view spans them all).
    m_context.submitAndWait([&](VkCommandBuffer cmd) {
        transitionImage(cmd, m_image.image(), VK_IMAGE_ASPECT_DEPTH_BIT, info.layers,
                        VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                        VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0, VK_PIPELINE_STAGE_TRANSFER_BIT,
                        VK_ACCESS_TRANSFER_WRITE_BIT);
        VkClearDepthStencilValue clear{1.0f, 0};
        VkImageSubresourceRange range{VK_IMAGE_ASPECT_DEPTH_BIT, 0, 1, 0, info.layers};
        vkCmdClearDepthStencilImage(cmd, m_image.image(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                    &clear, 1, &range);
        transitionImage(cmd, m_image.image(), VK_IMAGE_ASPECT_DEPTH_BIT, info.layers,
                        VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                        VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT,
                        VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                        VK_ACCESS_SHADER_READ_BIT);
    });
    m_imageChanged = true;
    for (auto& s : m_state)
        s.valid = false;
}

bool ShadowMaps::takeImageChanged() {
    const bool changed = m_imageChanged;
    m_imageChanged = false;
    return changed;
}

void ShadowMaps::update(const Level& level, const std::vector<std::pair<int, int>>& changedCells,
                        bool layoutReset, float farPlane) {
    m_lightCount = std::min<int>(static_cast<int>(level.lights.size()), kMaxLights);
    if (m_lightCount > m_capacity)
        allocate(((m_lightCount + 3) / 4) * 4);
    const LevelGrid grid(level);
    const glm::vec3 dirs[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    const glm::vec3 ups[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1},
                              {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
    const glm::mat4 proj = glm::perspective(glm::radians(90.0f), 1.0f, kNear, farPlane);
    for (int i = 0; i < m_lightCount; ++i) {
        const Light& light = level.lights[i];
        const glm::vec3 p(light.position.x, light.position.y, light.position.z);
        LightState& s = m_state[i];
        bool dirty = !s.valid || s.position != p || s.farPlane != farPlane || layoutReset;
        bool inside = false;
        if (!dirty && !changedCells.empty()) {
            std::set<std::pair<int, int>> reach = reachFrom(level, grid, p, inside);
            for (const auto& c : changedCells)
                if (!inside || reach.count(c) || s.reach.count(c))
                    dirty = true;
        }
        if (dirty || !changedCells.empty())
            s.reach = reachFrom(level, grid, p, inside);
        if (dirty) {
            s.valid = true;
            s.position = p;
            s.farPlane = farPlane;
            for (int f = 0; f < 6; ++f)
                m_matrices[i * 6 + f] = proj * glm::lookAt(p, p + dirs[f], ups[f]);
        }
        m_dirty[i] = m_dirty[i] || dirty;
    }
}

void ShadowMaps::record(VkCommandBuffer cmd, VkBuffer vertices, VkBuffer indices,
                        const std::function<DrawRanges(int light)>& ranges) {
    m_lastRendered = 0;
    for (int i = 0; i < m_lightCount; ++i) {
        if (!m_dirty[i])
            continue;
        m_dirty[i] = false;
        ++m_lastRendered;
        const DrawRanges draws = ranges(i);
        for (int f = 0; f < 6; ++f) {
            VkClearValue clear{};
            clear.depthStencil = {1.0f, 0};
            VkRenderPassBeginInfo rb{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
            rb.renderPass = m_renderPass;
            rb.framebuffer = m_framebuffers[i * 6 + f];
            rb.renderArea = {{0, 0}, {std::uint32_t(m_faceSize), std::uint32_t(m_faceSize)}};
            rb.clearValueCount = 1;
            rb.pClearValues = &clear;
            vkCmdBeginRenderPass(cmd, &rb, VK_SUBPASS_CONTENTS_INLINE);
            if (!draws.empty()) {
                VkViewport viewport{0, 0, float(m_faceSize), float(m_faceSize), 0.0f, 1.0f};
                VkRect2D scissor{{0, 0}, {std::uint32_t(m_faceSize), std::uint32_t(m_faceSize)}};
                vkCmdSetViewport(cmd, 0, 1, &viewport);
                vkCmdSetScissor(cmd, 0, 1, &scissor);
                vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m_pipeline);
                vkCmdPushConstants(cmd, m_layout, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(glm::mat4),
                                   &m_matrices[i * 6 + f]);
                VkDeviceSize offset = 0;
                vkCmdBindVertexBuffers(cmd, 0, 1, &vertices, &offset);
                vkCmdBindIndexBuffer(cmd, indices, 0, VK_INDEX_TYPE_UINT32);
                for (const auto& [first, count] : draws)
                    vkCmdDrawIndexed(cmd, count, 1, first, 0, 0);
            }
            vkCmdEndRenderPass(cmd);
        }
    }
}

} // namespace mrt::render
