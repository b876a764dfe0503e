#pragma once

#include <vulkan/vulkan.h>

#include <cstddef>

namespace mrt::render {

class VulkanContext;

/// A host-visible, persistently mapped buffer (vertex, uniform, staging, readback). On
/// lavapipe all memory is host memory, so there is nothing to gain from device-local copies.
class GpuBuffer {
public:
    GpuBuffer() = default;
    GpuBuffer(const VulkanContext& context, VkDeviceSize size, VkBufferUsageFlags usage);
    ~GpuBuffer();
    GpuBuffer(GpuBuffer&& other) noexcept;
    GpuBuffer& operator=(GpuBuffer&& other) noexcept;
    GpuBuffer(const GpuBuffer&) = delete;
    GpuBuffer& operator=(const GpuBuffer&) = delete;

    VkBuffer buffer() const { return m_buffer; }
    VkDeviceSize size() const { return m_size; }
    void* mapped() const { return m_mapped; }
    explicit operator bool() const { return m_buffer != VK_NULL_HANDLE; }

private:
    void release();

    VkDevice m_device = VK_NULL_HANDLE;
    VkBuffer m_buffer = VK_NULL_HANDLE;
    VkDeviceMemory m_memory = VK_NULL_HANDLE;
    VkDeviceSize m_size = 0;
    void* m_mapped = nullptr;
};

} // namespace mrt::render
