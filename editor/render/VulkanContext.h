#pragma once

#include <vulkan/vulkan.h>

#include <atomic>
#include <functional>
#include <string>
#include <vector>

namespace mrt::render {

/// Options for creating the Vulkan instance and device.
struct VulkanContextOptions {
    bool validation = false;                     ///< enable VK_LAYER_KHRONOS_validation
    std::vector<const char*> instanceExtensions; ///< e.g. what GLFW needs for a surface
    /// Creates the window surface once the instance exists; empty for offscreen only.
    std::function<VkSurfaceKHR(VkInstance)> createSurface;
};

/// Instance, device, one graphics queue and a command pool: what every renderer part shares.
/// A debug messenger counts validation warnings and errors (tests require zero).
class VulkanContext {
public:
    explicit VulkanContext(const VulkanContextOptions& options);
    ~VulkanContext();
    VulkanContext(const VulkanContext&) = delete;
    VulkanContext& operator=(const VulkanContext&) = delete;

    VkInstance instance() const { return m_instance; }
    VkPhysicalDevice physicalDevice() const { return m_physicalDevice; }
    VkDevice device() const { return m_device; }
    VkQueue queue() const { return m_queue; }
    std::uint32_t queueFamily() const { return m_queueFamily; }
    VkCommandPool commandPool() const { return m_commandPool; }
    VkSurfaceKHR surface() const { return m_surface; }
    /// Device name ("llvmpipe (LLVM 15.0.6, 256 bits)").
    const std::string& deviceName() const { return m_deviceName; }
    /// True for a software rasterizer (lavapipe): rendering then competes with the solver for
    /// the same cores.
    bool rasterizesOnCpu() const { return m_cpuDevice; }
    /// Validation warnings and errors seen so far (0 without a debug messenger).
    int validationMessageCount() const { return m_messages.load(); }
    /// True when a debug messenger is installed (validation active and debug utils present).
    bool hasDebugMessenger() const { return m_messenger != VK_NULL_HANDLE; }

    /// Memory type index with these properties among `typeBits`.
    std::uint32_t memoryType(std::uint32_t typeBits, VkMemoryPropertyFlags properties) const;
    /// Record with `record` into a fresh command buffer, submit and wait.
    void submitAndWait(const std::function<void(VkCommandBuffer)>& record) const;

private:
    static VKAPI_ATTR VkBool32 VKAPI_CALL
    onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT type,
              const VkDebugUtilsMessengerCallbackDataEXT* data, void* user);

    VkInstance m_instance = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT m_messenger = VK_NULL_HANDLE;
    VkSurfaceKHR m_surface = VK_NULL_HANDLE;
    VkPhysicalDevice m_physicalDevice = VK_NULL_HANDLE;
    VkDevice m_device = VK_NULL_HANDLE;
    VkQueue m_queue = VK_NULL_HANDLE;
    std::uint32_t m_queueFamily = 0;
    VkCommandPool m_commandPool = VK_NULL_HANDLE;
    VkPhysicalDeviceMemoryProperties m_memory{};
    std::string m_deviceName;
    bool m_cpuDevice = false;
    std::atomic<int> m_messages{0};
};

} // namespace mrt::render
