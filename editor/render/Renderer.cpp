#include "Renderer.h"

#include "EmbeddedShaders.h"
#include "ObjectInstances.h"
#include "Overlay.h"
#include "SphereMesh.h"
#include "VkCheck.h"
#include "VulkanContext.h"

#include "mrt/transport/DirectLight.h"
#include "mrt/util/Check.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace mrt::render {

namespace {

constexpr VkFormat kAtlasFormat = VK_FORMAT_R16G16B16A16_SFLOAT;
/// Icosphere subdivisions: 320 triangles for an object (smooth silhouette at editor zoom),
/// 80 for a 12 cm probe sphere (a few pixels across; a maze has thousands of probes).
constexpr int kObjectSphereSubdivisions = 2;
constexpr int kProbeSphereSubdivisions = 1;

VkShaderModule loadShader(VkDevice device, const char* name) {
    const ShaderCode code = embeddedShader(name);
    MRT_CHECK(code.bytes > 0, "shader %s is not embedded", name);
    VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = code.bytes;
    info.pCode = code.words;
    VkShaderModule module;
    MRT_VK_CHECK(vkCreateShaderModule(device, &info, nullptr, &module));
    return module;
}

/// What, when it changes, needs new face geometry: cells, materials, cell size, resolution.
std::vector<double> layoutSignature(const Level& level, int resolution) {
    std::vector<double> s{level.cellSize, double(resolution)};
    for (int i = 0; i < static_cast<int>(level.cells.size()); ++i) {
        const Cell& c = level.cells[i];
        s.insert(s.end(), {double(c.x), double(c.z), double(c.module), double(c.rotation)});
        for (SurfaceGroup g : {SurfaceGroup::Floor, SurfaceGroup::Ceiling, SurfaceGroup::Wall}) {
            const Vec3 a = level.albedo(i, g);
            s.insert(s.end(), {a.x, a.y, a.z});
        }
    }
    return s;
}

} // namespace

VkRenderPass Renderer::createRenderPass(const VulkanContext& context, VkFormat format,
                                        VkImageLayout finalLayout) {
    VkAttachmentDescription att[2]{};
    att[0].format = format;
    att[0].samples = VK_SAMPLE_COUNT_1_BIT;
    att[0].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    att[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    att[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    att[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    att[0].finalLayout = finalLayout;
    att[1].format = kDepthFormat;
    att[1].samples = VK_SAMPLE_COUNT_1_BIT;
    att[1].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    att[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att[1].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    att[1].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att[1].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    att[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    VkAttachmentReference color{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkAttachmentReference depth{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    VkSubpassDescription subpass{};
    subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    subpass.colorAttachmentCount = 1;
    subpass.pColorAttachments = &color;
    subpass.pDepthStencilAttachment = &depth;
    VkSubpassDependency deps[2]{};
    deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
    deps[0].dstSubpass = 0;
    deps[0].srcStageMask =
        VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
    deps[0].dstStageMask =
        VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT;
    deps[0].srcAccessMask = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    deps[0].dstAccessMask =
        VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    deps[1].srcSubpass = 0;
    deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
    deps[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    deps[1].dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT;
    deps[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    deps[1].dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
    VkRenderPassCreateInfo info{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    info.attachmentCount = 2;
    info.pAttachments = att;
    info.subpassCount = 1;
    info.pSubpasses = &subpass;
    info.dependencyCount = 2;
    info.pDependencies = deps;
    VkRenderPass pass;
    MRT_VK_CHECK(vkCreateRenderPass(context.device(), &info, nullptr, &pass));
    return pass;
}

Renderer::Renderer(const VulkanContext& context, VkRenderPass renderPass,
                   const RendererOptions& options)
    : m_context(context), m_renderPass(renderPass) {
    VkDevice device = context.device();
    VkDescriptorSetLayoutBinding bindings[5]{};
    bindings[0] = {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1,
                   VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
    bindings[1] = {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT,
                   nullptr};
    bindings[2] = {2, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT,
                   nullptr};
    bindings[3] = {3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1,
                   VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
    bindings[4] = {4, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1,
                   VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
    VkDescriptorSetLayoutCreateInfo sl{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    sl.bindingCount = 5;
    sl.pBindings = bindings;
    MRT_VK_CHECK(vkCreateDescriptorSetLayout(device, &sl, nullptr, &m_setLayout));
    VkDescriptorPoolSize sizes[3] = {{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1},
                                     {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 2},
                                     {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2}};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.maxSets = 1;
    pi.poolSizeCount = 3;
    pi.pPoolSizes = sizes;
    MRT_VK_CHECK(vkCreateDescriptorPool(device, &pi, nullptr, &m_pool));
    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = m_pool;
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &m_setLayout;
    MRT_VK_CHECK(vkAllocateDescriptorSets(device, &ai, &m_set));

    VkPipelineLayoutCreateInfo li{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    li.setLayoutCount = 1;
    li.pSetLayouts = &m_setLayout;
    MRT_VK_CHECK(vkCreatePipelineLayout(device, &li, nullptr, &m_levelLayout));
    VkPushConstantRange push{VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(glm::mat4)};
    VkPipelineLayoutCreateInfo cl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    cl.pushConstantRangeCount = 1;
    cl.pPushConstantRanges = &push;
    MRT_VK_CHECK(vkCreatePipelineLayout(device, &cl, nullptr, &m_colorLayout));

    // Faces are wound counter-clockwise seen from inside their cell: culling back faces
    // cuts away the ceilings and the outer walls facing the camera (the editor's cutaway).
    // A depth pre-pass first, so the lighting shader (the frame's main cost on lavapipe)
    // runs once per pixel however the faces overlap.
    m_depthPrepass =
        createPipeline("level.vert", nullptr, Vertices::Face, VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST,
                       true, VK_CULL_MODE_BACK_BIT);
    // Shading pipelines, one per view mode, are created on first use (record()).
    m_linesDepth = createPipeline("color.vert", "color.frag", Vertices::Color,
                                  VK_PRIMITIVE_TOPOLOGY_LINE_LIST, true, VK_CULL_MODE_NONE);
    m_linesFront = createPipeline("color.vert", "color.frag", Vertices::Color,
                                  VK_PRIMITIVE_TOPOLOGY_LINE_LIST, false, VK_CULL_MODE_NONE);
    m_trisScreen = createPipeline("color.vert", "color.frag", Vertices::Color,
                                  VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST, false, VK_CULL_MODE_NONE);

    // The two unit spheres, in one vertex and one index buffer (the coarse one after the fine).
    const SphereMesh fine = icosphere(kObjectSphereSubdivisions),
                     coarse = icosphere(kProbeSphereSubdivisions);
    m_fineIndexCount = static_cast<std::uint32_t>(fine.indices.size());
    m_coarseFirstIndex = m_fineIndexCount;
    m_coarseIndexCount = static_cast<std::uint32_t>(coarse.indices.size());
    m_coarseVertexOffset = static_cast<std::int32_t>(fine.vertices.size());
    const std::size_t sphereVertices = fine.vertices.size() + coarse.vertices.size();
    m_sphereVertices = GpuBuffer(context, sphereVertices * sizeof(ObjectVertex),
                                 VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    m_sphereIndices = GpuBuffer(context, (m_fineIndexCount + m_coarseIndexCount) * 4,
                                VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
    auto* sphereVertex = static_cast<ObjectVertex*>(m_sphereVertices.mapped());
    std::memcpy(sphereVertex, fine.vertices.data(), fine.vertices.size() * sizeof(ObjectVertex));
    std::memcpy(sphereVertex + fine.vertices.size(), coarse.vertices.data(),
                coarse.vertices.size() * sizeof(ObjectVertex));
    auto* sphereIndex = static_cast<std::uint32_t*>(m_sphereIndices.mapped());
    std::memcpy(sphereIndex, fine.indices.data(), fine.indices.size() * 4);
    std::memcpy(sphereIndex + m_fineIndexCount, coarse.indices.data(), coarse.indices.size() * 4);

    VkSamplerCreateInfo si{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    si.magFilter = si.minFilter = VK_FILTER_LINEAR;
    si.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    si.addressModeU = si.addressModeV = si.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    si.maxLod = 0.0f;
    MRT_VK_CHECK(vkCreateSampler(device, &si, nullptr, &m_atlasSampler));

    m_shadows = std::make_unique<ShadowMaps>(context, options.shadowMapSize);
    // Device timestamps, to say where a frame's time goes.
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(context.physicalDevice(), &props);
    if (props.limits.timestampComputeAndGraphics) {
        m_timestampPeriodNs = props.limits.timestampPeriod;
        VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
        qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
        qi.queryCount = 3;
        MRT_VK_CHECK(vkCreateQueryPool(device, &qi, nullptr, &m_queries));
    }
    m_uniforms = GpuBuffer(context, sizeof(FrameUniforms), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT);
    m_geometry = std::make_unique<LevelGeometry>();
}

Renderer::~Renderer() {
    VkDevice device = m_context.device();
    vkDeviceWaitIdle(device);
    vkDestroySampler(device, m_atlasSampler, nullptr);
    if (m_queries)
        vkDestroyQueryPool(device, m_queries, nullptr);
    for (VkPipeline p : {m_depthPrepass, m_linesDepth, m_linesFront, m_trisScreen})
        vkDestroyPipeline(device, p, nullptr);
    for (VkPipeline p : m_levelPipelines)
        if (p)
            vkDestroyPipeline(device, p, nullptr);
    for (VkPipeline p : m_objectPipelines)
        if (p)
            vkDestroyPipeline(device, p, nullptr);
    vkDestroyPipelineLayout(device, m_levelLayout, nullptr);
    vkDestroyPipelineLayout(device, m_colorLayout, nullptr);
    vkDestroyDescriptorPool(device, m_pool, nullptr);
    vkDestroyDescriptorSetLayout(device, m_setLayout, nullptr);
}

VkPipeline Renderer::createPipeline(const char* vert, const char* frag, Vertices vertices,
                                    VkPrimitiveTopology topology, bool depthTest,
                                    VkCullModeFlags cull, bool depthEqual, int viewMode) {
    VkDevice device = m_context.device();
    VkShaderModule vs = loadShader(device, vert),
                   fs = frag ? loadShader(device, frag) : VK_NULL_HANDLE;
    VkPipelineShaderStageCreateInfo stages[2]{};
    stages[0] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO,
                 nullptr,
                 0,
                 VK_SHADER_STAGE_VERTEX_BIT,
                 vs,
                 "main",
                 nullptr};
    stages[1] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO,
                 nullptr,
                 0,
                 VK_SHADER_STAGE_FRAGMENT_BIT,
                 fs,
                 "main",
                 nullptr};
    const VkSpecializationMapEntry entry{0, 0, sizeof(std::int32_t)};
    const std::int32_t specialized = viewMode;
    const VkSpecializationInfo spec{1, &entry, sizeof specialized, &specialized};
    if (viewMode >= 0)
        stages[1].pSpecializationInfo = &spec;
    std::vector<VkVertexInputAttributeDescription> attrs;
    VkVertexInputBindingDescription binding{};
    if (vertices == Vertices::Face) {
        binding = {0, sizeof(FaceVertex), VK_VERTEX_INPUT_RATE_VERTEX};
        attrs = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(FaceVertex, position)},
                 {1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(FaceVertex, normal)},
                 {2, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(FaceVertex, albedo)},
                 {3, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(FaceVertex, atlasUv)},
                 {4, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(FaceVertex, faceUv)},
                 {5, 0, VK_FORMAT_R32_SINT, offsetof(FaceVertex, cell)}};
    } else if (vertices == Vertices::Object) {
        binding = {0, sizeof(ObjectVertex), VK_VERTEX_INPUT_RATE_VERTEX};
        attrs = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(ObjectVertex, position)}};
    } else {
        binding = {0, sizeof(ColorVertex), VK_VERTEX_INPUT_RATE_VERTEX};
        attrs = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(ColorVertex, position)},
                 {1, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(ColorVertex, color)}};
    }
    VkPipelineVertexInputStateCreateInfo vi{
        VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vi.vertexBindingDescriptionCount = 1;
    vi.pVertexBindingDescriptions = &binding;
    vi.vertexAttributeDescriptionCount = static_cast<std::uint32_t>(attrs.size());
    vi.pVertexAttributeDescriptions = attrs.data();
    VkPipelineInputAssemblyStateCreateInfo ia{
        VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    ia.topology = topology;
    VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    vp.viewportCount = 1;
    vp.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo rs{
        VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    rs.polygonMode = VK_POLYGON_MODE_FILL;
    rs.cullMode = cull;
    rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    rs.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo ms{
        VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo ds{
        VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    ds.depthTestEnable = depthTest ? VK_TRUE : VK_FALSE;
    ds.depthWriteEnable = depthTest && !depthEqual ? VK_TRUE : VK_FALSE;
    ds.depthCompareOp = depthEqual ? VK_COMPARE_OP_EQUAL : VK_COMPARE_OP_LESS_OR_EQUAL;
    VkPipelineColorBlendAttachmentState blend{};
    // Only the overlay blends (translucent gizmos); shaded surfaces are opaque.
    blend.blendEnable = vertices == Vertices::Color ? VK_TRUE : VK_FALSE;
    blend.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
    blend.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    blend.colorBlendOp = VK_BLEND_OP_ADD;
    blend.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
    blend.dstAlphaBlendFactor = VK_BLEND_FACTOR_ZERO;
    blend.alphaBlendOp = VK_BLEND_OP_ADD;
    blend.colorWriteMask = frag ? VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT |
                                      VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT
                                : 0;
    VkPipelineColorBlendStateCreateInfo cb{
        VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    cb.attachmentCount = 1;
    cb.pAttachments = &blend;
    const VkDynamicState dyn[2] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dy{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dy.dynamicStateCount = 2;
    dy.pDynamicStates = dyn;
    VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    info.stageCount = frag ? 2 : 1;
    info.pStages = stages;
    info.pVertexInputState = &vi;
    info.pInputAssemblyState = &ia;
    info.pViewportState = &vp;
    info.pRasterizationState = &rs;
    info.pMultisampleState = &ms;
    info.pDepthStencilState = &ds;
    info.pColorBlendState = &cb;
    info.pDynamicState = &dy;
    info.layout = vertices == Vertices::Color ? m_colorLayout : m_levelLayout;
    info.renderPass = m_renderPass;
    VkPipeline pipeline;
    MRT_VK_CHECK(vkCreateGraphicsPipelines(device, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline));
    vkDestroyShaderModule(device, vs, nullptr);
    if (fs)
        vkDestroyShaderModule(device, fs, nullptr);
    return pipeline;
}

void Renderer::updateDescriptors() {
    VkDescriptorBufferInfo ub{m_uniforms.buffer(), 0, sizeof(FrameUniforms)};
    VkDescriptorImageInfo atlas{m_atlasSampler, m_atlasImage.view(),
                                VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkDescriptorImageInfo shadow{m_shadows->sampler(), m_shadows->view(),
                                 VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkDescriptorBufferInfo masks{m_cellLights.buffer(), 0, VK_WHOLE_SIZE};
    VkDescriptorBufferInfo objects{m_objects.buffer(), 0, VK_WHOLE_SIZE};
    VkWriteDescriptorSet w[5]{};
    for (int i = 0; i < 5; ++i) {
        w[i].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
        w[i].dstSet = m_set;
        w[i].dstBinding = static_cast<std::uint32_t>(i);
        w[i].descriptorCount = 1;
        w[i].descriptorType = i == 0 ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER
                                     : (i >= 3 ? VK_DESCRIPTOR_TYPE_STORAGE_BUFFER
                                               : VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER);
    }
    w[3].pBufferInfo = &masks;
    w[4].pBufferInfo = &objects;
    w[0].pBufferInfo = &ub;
    w[1].pImageInfo = &atlas;
    w[2].pImageInfo = &shadow;
    vkUpdateDescriptorSets(m_context.device(), 5, w, 0, nullptr);
}

void Renderer::prepare(const RenderScene& scene, VkExtent2D extent) {
    const auto start = std::chrono::steady_clock::now();
    MRT_CHECK(scene.level != nullptr, "RenderScene without a level");
    const Level& level = *scene.level;
    m_level = scene.level;
    m_view = scene.view;
    m_stats = RenderStats{};
    m_covered.clear();
    for (const PixelRect& r : scene.covered) {
        const int x0 = std::max(r.x, 0), y0 = std::max(r.y, 0);
        const int x1 = std::min(r.x + r.width, int(extent.width));
        const int y1 = std::min(r.y + r.height, int(extent.height));
        if (x1 > x0 && y1 > y0)
            m_covered.push_back(
                {{{x0, y0}, {std::uint32_t(x1 - x0), std::uint32_t(y1 - y0)}}, 0, 1});
    }
    if (m_queries && m_queriesWritten) {
        std::uint64_t t[3] = {};
        if (vkGetQueryPoolResults(m_context.device(), m_queries, 0, 3, sizeof t, t,
                                  sizeof(std::uint64_t), VK_QUERY_RESULT_64_BIT) == VK_SUCCESS) {
            m_stats.gpuShadowMs = double(t[1] - t[0]) * m_timestampPeriodNs * 1e-6;
            m_stats.gpuMainMs = double(t[2] - t[1]) * m_timestampPeriodNs * 1e-6;
        }
    }

    // Geometry: rebuilt when cells, materials or the resolution changed.
    std::vector<double> signature = layoutSignature(level, scene.resolution);
    std::vector<std::pair<int, int>> changedCells;
    const bool layoutChanged = signature != m_layoutSignature;
    if (layoutChanged) {
        m_layoutSignature = std::move(signature);
        m_geometry = std::make_unique<LevelGeometry>(level, scene.resolution);
        std::map<std::pair<int, int>, std::pair<int, int>> cells;
        for (const Cell& c : level.cells)
            cells[{c.x, c.z}] = {int(c.module), c.rotation};
        for (const auto& [xz, m] : cells) {
            auto it = m_cellModules.find(xz);
            if (it == m_cellModules.end() || it->second != m)
                changedCells.push_back(xz);
        }
        for (const auto& [xz, m] : m_cellModules)
            if (!cells.count(xz))
                changedCells.push_back(xz);
        m_cellModules = std::move(cells);
        const auto& verts = m_geometry->vertices();
        const auto& idx = m_geometry->indices();
        if (!verts.empty()) {
            const VkDeviceSize vb = verts.size() * sizeof(FaceVertex), ib = idx.size() * 4;
            if (!m_vertices || m_vertices.size() < vb)
                m_vertices = GpuBuffer(m_context, vb, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
            if (!m_indices || m_indices.size() < ib)
                m_indices = GpuBuffer(m_context, ib, VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
            std::memcpy(m_vertices.mapped(), verts.data(), vb);
            std::memcpy(m_indices.mapped(), idx.data(), ib);
        }
        // A new atlas image when the size changed.
        const auto w = static_cast<std::uint32_t>(m_geometry->atlasWidth());
        const auto h = static_cast<std::uint32_t>(m_geometry->atlasHeight());
        if (!m_atlasImage || m_atlasImage.info().width != w || m_atlasImage.info().height != h) {
            GpuImageInfo info;
            info.format = kAtlasFormat;
            info.width = w;
            info.height = h;
            info.usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
            m_atlasImage = GpuImage(m_context, info);
            m_atlasStaging =
                GpuBuffer(m_context, VkDeviceSize(w) * h * 8, VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
            m_atlasLayoutReady = false;
            m_descriptorsDirty = true;
        }
        m_atlasDirty = true;
    }
    // GI atlas: refilled when a new relight arrived or the geometry changed.
    if (scene.lit.lighting.get() != m_litLighting || scene.lit.reference.get() != m_litReference) {
        m_litLighting = scene.lit.lighting.get();
        m_litReference = scene.lit.reference.get();
        m_atlas.update(scene.lit);
        m_atlasDirty = true;
    }
    if (m_atlasDirty) {
        m_atlas.writeTexels(*m_geometry, static_cast<std::uint16_t*>(m_atlasStaging.mapped()));
    }

    // Which lights can reach which cells.
    m_culling.update(level, layoutChanged);
    const auto& masks = m_culling.cellMasks();
    const VkDeviceSize maskBytes = masks.size() * sizeof(std::uint32_t);
    if (!m_cellLights || m_cellLights.size() < maskBytes) {
        m_cellLights = GpuBuffer(m_context, std::max<VkDeviceSize>(maskBytes, 256) * 2,
                                 VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
        m_descriptorsDirty = true;
    }
    std::memcpy(m_cellLights.mapped(), masks.data(), maskBytes);

    // Sphere instances: objects where they are now, SH from the newest probes (every frame:
    // a few lookups, so a dragged object is relit as it moves).
    const ObjectInstances spheres = buildObjectInstances(scene, masks);
    m_objectCount = static_cast<std::uint32_t>(spheres.objectCount);
    m_probeCount = static_cast<std::uint32_t>(spheres.instances.size()) - m_objectCount;
    const VkDeviceSize objectBytes = spheres.instances.size() * sizeof(GpuObject);
    if (!m_objects || m_objects.size() < objectBytes) {
        // Never empty: the descriptor needs a buffer even with nothing to draw.
        m_objects = GpuBuffer(m_context, std::max<VkDeviceSize>(objectBytes * 2, 4096),
                              VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
        m_descriptorsDirty = true;
    }
    if (objectBytes > 0)
        std::memcpy(m_objects.mapped(), spheres.instances.data(), objectBytes);

    // Shadow maps: which lights need a new map.
    const glm::vec3 lo = m_geometry->boundsMin(), hi = m_geometry->boundsMax();
    float farPlane = std::max(4.0f, glm::length(hi - lo) * 1.1f + 2.0f);
    farPlane = std::exp2(std::ceil(std::log2(farPlane))); // stable while editing inside the bounds
    m_shadows->update(level, changedCells, m_firstLayout, farPlane);
    m_firstLayout = false;
    if (m_shadows->takeImageChanged())
        m_descriptorsDirty = true;
    if (m_descriptorsDirty && m_atlasImage) {
        updateDescriptors();
        m_descriptorsDirty = false;
    }

    // Uniforms.
    const float aspect = float(extent.width) / float(std::max(1u, extent.height));
    m_clipFromWorld = scene.camera.clipFromWorld(aspect);
    FrameUniforms u{};
    u.viewProj = m_clipFromWorld;
    u.cameraPos = glm::vec4(scene.camera.position(), scene.exposure);
    m_stats.errorScale = m_atlas.maxError() > 0 ? m_atlas.maxError() : 1.0;
    u.params = glm::vec4(float(minLightDistance(level.cellSize, scene.resolution)),
                         float(m_stats.errorScale), m_shadows->normalBias(), 0.0f);
    const int lightCount = std::min<int>(static_cast<int>(level.lights.size()), kMaxLights);
    u.modes = glm::ivec4(int(scene.view), lightCount, scene.selectedCell, scene.hoveredCell);
    u.modes2 = glm::ivec4(scene.resolution, scene.selectedLight, 0, 0);
    u.shadow = glm::vec4(ShadowMaps::kNear, farPlane, 0.0f, 0.0f);
    for (int i = 0; i < lightCount; ++i) {
        const Light& l = level.lights[i];
        const float deg = 3.14159265f / 180.0f;
        const glm::vec3 d = glm::normalize(glm::vec3(l.direction.x, l.direction.y, l.direction.z));
        u.lights[i].positionType = glm::vec4(l.position.x, l.position.y, l.position.z,
                                             l.type == LightType::Spot ? 1.0f : 0.0f);
        u.lights[i].intensity = glm::vec4(l.intensity.x, l.intensity.y, l.intensity.z, 1.0f);
        u.lights[i].directionCos = glm::vec4(d, std::cos(float(l.outerAngle) * deg));
        u.lights[i].params = glm::vec4(std::cos(float(l.innerAngle) * deg), 0, 0, 0);
    }
    std::memcpy(m_uniforms.mapped(), &u, sizeof u);

    // Overlay: one buffer, three ranges.
    const OverlayGeometry overlay = buildOverlay(scene);
    m_depthLineCount = static_cast<std::uint32_t>(overlay.depthLines.size());
    m_frontLineCount = static_cast<std::uint32_t>(overlay.frontLines.size());
    m_screenTriCount = static_cast<std::uint32_t>(overlay.screenTris.size());
    const std::size_t total = m_depthLineCount + m_frontLineCount + m_screenTriCount;
    if (total > 0) {
        const VkDeviceSize bytes = total * sizeof(ColorVertex);
        if (!m_overlay || m_overlay.size() < bytes)
            m_overlay = GpuBuffer(m_context, bytes * 2, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
        auto* dst = static_cast<ColorVertex*>(m_overlay.mapped());
        std::memcpy(dst, overlay.depthLines.data(), m_depthLineCount * sizeof(ColorVertex));
        std::memcpy(dst + m_depthLineCount, overlay.frontLines.data(),
                    m_frontLineCount * sizeof(ColorVertex));
        std::memcpy(dst + m_depthLineCount + m_frontLineCount, overlay.screenTris.data(),
                    m_screenTriCount * sizeof(ColorVertex));
    }
    m_stats.objectsDrawn = static_cast<int>(m_objectCount);
    m_stats.probesDrawn = static_cast<int>(m_probeCount);
    m_stats.triangles = static_cast<int>(
        m_geometry->indices().size() / 3 +
        (m_objectCount * m_fineIndexCount + m_probeCount * m_coarseIndexCount) / 3);
    m_stats.prepareMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void Renderer::record(VkCommandBuffer cmd, VkFramebuffer framebuffer, VkExtent2D extent,
                      const std::function<void(VkCommandBuffer)>& extra) {
    if (m_queries) {
        vkCmdResetQueryPool(cmd, m_queries, 0, 3);
        vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, m_queries, 0);
    }
    // Upload the GI atlas.
    if (m_atlasDirty && m_atlasImage) {
        const auto& info = m_atlasImage.info();
        transitionImage(cmd, m_atlasImage.image(), VK_IMAGE_ASPECT_COLOR_BIT, 1,
                        m_atlasLayoutReady ? VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL
                                           : VK_IMAGE_LAYOUT_UNDEFINED,
                        VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                        VK_ACCESS_SHADER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                        VK_ACCESS_TRANSFER_WRITE_BIT);
        VkBufferImageCopy copy{};
        copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        copy.imageExtent = {info.width, info.height, 1};
        vkCmdCopyBufferToImage(cmd, m_atlasStaging.buffer(), m_atlasImage.image(),
                               VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
        transitionImage(cmd, m_atlasImage.image(), VK_IMAGE_ASPECT_COLOR_BIT, 1,
                        VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                        VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT,
                        VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                        VK_ACCESS_SHADER_READ_BIT);
        m_atlasLayoutReady = true;
        m_atlasDirty = false;
        m_stats.atlasUploaded = true;
    }
    const auto indexCount = static_cast<std::uint32_t>(m_geometry->indices().size());
    // Each light's map gets the cells it reaches and their neighbours (whose walls can
    // coincide with a reached cell's open side).
    const Level* level = m_level;
    m_shadows->record(cmd, m_vertices.buffer(), m_indices.buffer(), [&](int light) {
        ShadowMaps::DrawRanges ranges;
        if (!level || indexCount == 0)
            return ranges;
        const int cells = static_cast<int>(level->cells.size());
        std::vector<bool> draw(cells, false);
        for (int c = 0; c < cells; ++c) {
            if (!m_culling.reaches(light, c))
                continue;
            draw[c] = true;
            for (Side side : kAllSides) {
                const auto step = sideStep(side);
                const int n =
                    level->findCell(level->cells[c].x + step[0], level->cells[c].z + step[1]);
                if (n >= 0)
                    draw[n] = true;
            }
        }
        for (int c = 0; c < cells;) {
            if (!draw[c]) {
                ++c;
                continue;
            }
            int e = c;
            while (e < cells && draw[e])
                ++e;
            const std::uint32_t first = m_geometry->cellFirstIndex(c);
            ranges.push_back({first, m_geometry->cellFirstIndex(e) - first});
            c = e;
        }
        return ranges;
    });
    m_stats.shadowMapsRendered = m_shadows->lastRendered();
    if (m_queries)
        vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, m_queries, 1);

    VkClearValue clears[2]{};
    clears[0].color = {{0.045f, 0.05f, 0.06f, 1.0f}};
    clears[1].depthStencil = {1.0f, 0};
    VkRenderPassBeginInfo rb{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rb.renderPass = m_renderPass;
    rb.framebuffer = framebuffer;
    rb.renderArea = {{0, 0}, extent};
    rb.clearValueCount = 2;
    rb.pClearValues = clears;
    vkCmdBeginRenderPass(cmd, &rb, VK_SUBPASS_CONTENTS_INLINE);
    VkViewport viewport{0, 0, float(extent.width), float(extent.height), 0.0f, 1.0f};
    VkRect2D scissor{{0, 0}, extent};
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
    const VkDeviceSize zero = 0;
    if (!m_covered.empty()) {
        // Depth 0 (the near plane) where opaque panels cover the view: every level fragment
        // there fails the depth test before it is shaded, and the panels hide the spot anyway.
        VkClearAttachment near{VK_IMAGE_ASPECT_DEPTH_BIT, 0, {}};
        near.clearValue.depthStencil = {0.0f, 0};
        vkCmdClearAttachments(cmd, 1, &near, static_cast<std::uint32_t>(m_covered.size()),
                              m_covered.data());
    }
    if (indexCount > 0 && m_atlasLayoutReady) {
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m_levelLayout, 0, 1, &m_set,
                                0, nullptr);
        VkBuffer vb = m_vertices.buffer();
        vkCmdBindVertexBuffers(cmd, 0, 1, &vb, &zero);
        vkCmdBindIndexBuffer(cmd, m_indices.buffer(), 0, VK_INDEX_TYPE_UINT32);
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m_depthPrepass);
        vkCmdDrawIndexed(cmd, indexCount, 1, 0, 0, 0);
        VkPipeline& shading = m_levelPipelines[static_cast<int>(m_view)];
        if (!shading)
            shading = createPipeline("level.vert", "level.frag", Vertices::Face,
                                     VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST, true,
                                     VK_CULL_MODE_BACK_BIT, true, static_cast<int>(m_view));
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, shading);
        vkCmdDrawIndexed(cmd, indexCount, 1, 0, 0, 0);
    }
    // Spheres after the level, depth tested against it and writing depth (the overlay's
    // depth-tested lines then hide behind them). Instance i reads GpuObject i.
    if (m_objectCount + m_probeCount > 0 && m_atlasLayoutReady) {
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m_levelLayout, 0, 1, &m_set,
                                0, nullptr);
        VkPipeline& spheres = m_objectPipelines[static_cast<int>(m_view)];
        if (!spheres)
            spheres = createPipeline("object.vert", "object.frag", Vertices::Object,
                                     VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST, true,
                                     VK_CULL_MODE_BACK_BIT, false, static_cast<int>(m_view));
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, spheres);
        VkBuffer sb = m_sphereVertices.buffer();
        vkCmdBindVertexBuffers(cmd, 0, 1, &sb, &zero);
        vkCmdBindIndexBuffer(cmd, m_sphereIndices.buffer(), 0, VK_INDEX_TYPE_UINT32);
        if (m_objectCount)
            vkCmdDrawIndexed(cmd, m_fineIndexCount, m_objectCount, 0, 0, 0);
        if (m_probeCount)
            vkCmdDrawIndexed(cmd, m_coarseIndexCount, m_probeCount, m_coarseFirstIndex,
                             m_coarseVertexOffset, m_objectCount);
    }
    if (m_overlay) {
        VkBuffer ob = m_overlay.buffer();
        vkCmdBindVertexBuffers(cmd, 0, 1, &ob, &zero);
        const glm::mat4 identity(1.0f);
        if (m_depthLineCount) {
            vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m_linesDepth);
            vkCmdPushConstants(cmd, m_colorLayout, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(glm::mat4),
                               &m_clipFromWorld);
            vkCmdDraw(cmd, m_depthLineCount, 1, 0, 0);
        }
        if (m_frontLineCount) {
            vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m_linesFront);
            vkCmdPushConstants(cmd, m_colorLayout, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(glm::mat4),
                               &m_clipFromWorld);
            vkCmdDraw(cmd, m_frontLineCount, 1, m_depthLineCount, 0);
        }
        if (m_screenTriCount) {
            vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m_trisScreen);
            vkCmdPushConstants(cmd, m_colorLayout, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(glm::mat4),
                               &identity);
            vkCmdDraw(cmd, m_screenTriCount, 1, m_depthLineCount + m_frontLineCount, 0);
        }
    }
    if (extra)
        extra(cmd);
    vkCmdEndRenderPass(cmd);
    if (m_queries) {
        vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, m_queries, 2);
        m_queriesWritten = true;
    }
}

} // namespace mrt::render
