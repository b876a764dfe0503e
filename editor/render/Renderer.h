#pragma once

#include "GiAtlas.h"
#include "GpuBuffer.h"
#include "GpuImage.h"
#include "LevelGeometry.h"
#include "LightCulling.h"
#include "RenderScene.h"
#include "ShadowMaps.h"

#include <vulkan/vulkan.h>

#include <functional>
#include <map>
#include <memory>
#include <utility>
#include <vector>

namespace mrt::render {

class VulkanContext;

/// What the last frame cost and did.
struct RenderStats {
    double prepareMs = 0; ///< CPU: geometry, atlas, uniforms, overlay
    int shadowMapsRendered = 0;
    int triangles = 0;    ///< level faces plus spheres
    int objectsDrawn = 0; ///< dynamic objects drawn as spheres
    int probesDrawn = 0;  ///< probe spheres (probes view)
    bool atlasUploaded = false;
    double errorScale = 0;  ///< W/m^2 at the top of the error legend
    double gpuShadowMs = 0; ///< device time of the shadow passes (previous frame)
    double gpuMainMs = 0;   ///< device time of the main pass incl. overlay and UI (previous frame)
};

/// Options of the renderer.
struct RendererOptions {
    int shadowMapSize = 512; ///< texels per cube face edge
};

/// Draws a level: module faces with per-pixel direct light (cube shadow maps) and indirect
/// light from the GI atlas, tone mapped to sRGB; dynamic objects as spheres with the same
/// direct light and per-pixel probe SH irradiance (and, in the probes view, every probe as a
/// small sphere lit by its own SH); plus grid, gizmos and selection. The same
/// code records into an offscreen framebuffer or a swapchain image (the target owns the
/// render pass; see createRenderPass).
class Renderer {
public:
    Renderer(const VulkanContext& context, VkRenderPass renderPass,
             const RendererOptions& options = {});
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    /// A render pass of the kind the renderer draws into: one colour attachment of `format`
    /// (left in `finalLayout`) and a depth attachment.
    static VkRenderPass createRenderPass(const VulkanContext& context, VkFormat format,
                                         VkImageLayout finalLayout);
    /// Depth format of the main pass.
    static constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

    /// CPU-side work for a frame: rebuild what the scene changed. Call when the previous
    /// frame's commands have completed.
    void prepare(const RenderScene& scene, VkExtent2D extent);
    /// Record the frame: uploads, shadow passes, then the main pass into `framebuffer`;
    /// `extra` records more draws inside the main pass (ImGui).
    void record(VkCommandBuffer cmd, VkFramebuffer framebuffer, VkExtent2D extent,
                const std::function<void(VkCommandBuffer)>& extra = {});

    const RenderStats& stats() const { return m_stats; }
    const LevelGeometry& geometry() const { return *m_geometry; }
    const GiAtlas& atlas() const { return m_atlas; }

private:
    /// Vertex inputs of a pipeline: FaceVertex, ColorVertex or ObjectVertex.
    enum class Vertices { Face, Color, Object };
    /// `frag` null: depth only. `depthEqual`: test EQUAL against a pre-pass, no depth writes.
    /// `viewMode` >= 0 sets the fragment shader's specialization constant 0.
    VkPipeline createPipeline(const char* vert, const char* frag, Vertices vertices,
                              VkPrimitiveTopology topology, bool depthTest, VkCullModeFlags cull,
                              bool depthEqual = false, int viewMode = -1);
    void updateDescriptors();

    const VulkanContext& m_context;
    VkRenderPass m_renderPass;
    VkDescriptorSetLayout m_setLayout = VK_NULL_HANDLE;
    VkDescriptorPool m_pool = VK_NULL_HANDLE;
    VkDescriptorSet m_set = VK_NULL_HANDLE;
    VkPipelineLayout m_levelLayout = VK_NULL_HANDLE;
    VkPipelineLayout m_colorLayout = VK_NULL_HANDLE;
    VkPipeline m_depthPrepass = VK_NULL_HANDLE;
    VkPipeline m_levelPipelines[kViewModeCount] = {};  ///< per ViewMode, created on first use
    VkPipeline m_objectPipelines[kViewModeCount] = {}; ///< spheres, per ViewMode, on first use
    ViewMode m_view = ViewMode::Full;
    std::vector<VkClearRect> m_covered; ///< scene.covered clipped to the framebuffer
    VkPipeline m_linesDepth = VK_NULL_HANDLE;
    VkPipeline m_linesFront = VK_NULL_HANDLE;
    VkPipeline m_trisScreen = VK_NULL_HANDLE;
    VkSampler m_atlasSampler = VK_NULL_HANDLE;

    std::unique_ptr<ShadowMaps> m_shadows;
    std::unique_ptr<LevelGeometry> m_geometry;
    GiAtlas m_atlas;
    LightCulling m_culling;
    GpuBuffer m_cellLights; ///< per-cell light masks (storage buffer)
    GpuBuffer m_uniforms;
    GpuBuffer m_vertices, m_indices;
    GpuBuffer m_overlay;
    GpuBuffer m_sphereVertices, m_sphereIndices; ///< fine then coarse unit sphere
    GpuBuffer m_objects;                         ///< GpuObject per sphere instance (storage)
    GpuImage m_atlasImage;
    GpuBuffer m_atlasStaging;
    bool m_atlasDirty = false;
    bool m_atlasLayoutReady = false;
    bool m_descriptorsDirty = true;

    // Change detection.
    std::vector<double> m_layoutSignature;
    std::map<std::pair<int, int>, std::pair<int, int>> m_cellModules; ///< (x,z) -> (type, rot)
    const LevelLighting* m_litLighting = nullptr;
    const LevelLighting* m_litReference = nullptr;
    bool m_firstLayout = true;

    // Per-frame state between prepare() and record().
    glm::mat4 m_clipFromWorld{1.0f};
    std::uint32_t m_depthLineCount = 0, m_frontLineCount = 0, m_screenTriCount = 0;
    std::uint32_t m_objectCount = 0, m_probeCount = 0; ///< sphere instances, objects first
    /// Index ranges of the two spheres in m_sphereIndices: objects get the fine one, the
    /// (possibly thousands of) small probe spheres the coarse one.
    std::uint32_t m_fineIndexCount = 0, m_coarseFirstIndex = 0, m_coarseIndexCount = 0;
    std::int32_t m_coarseVertexOffset = 0;
    RenderStats m_stats;
    const Level* m_level = nullptr;         ///< the scene's level between prepare() and record()
    VkQueryPool m_queries = VK_NULL_HANDLE; ///< 3 timestamps: start, after shadows, end
    double m_timestampPeriodNs = 0;         ///< 0: no timestamps on this queue
    bool m_queriesWritten = false;
};

} // namespace mrt::render
