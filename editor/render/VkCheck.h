#pragma once

#include <vulkan/vulkan.h>

#include <cstdio>
#include <cstdlib>

namespace mrt::render {

/// Name of a VkResult ("VK_ERROR_DEVICE_LOST") for messages.
const char* vkResultName(VkResult result);

} // namespace mrt::render

/// Check a VkResult: anything but VK_SUCCESS is a bug or a lost device here, so print the call,
/// file and line, and stop.
#define MRT_VK_CHECK(call)                                                                         \
    do {                                                                                           \
        const VkResult mrtVkResult_ = (call);                                                      \
        if (mrtVkResult_ != VK_SUCCESS) {                                                          \
            std::fprintf(stderr, "%s:%d: %s failed: %s\n", __FILE__, __LINE__, #call,              \
                         ::mrt::render::vkResultName(mrtVkResult_));                               \
            std::abort();                                                                          \
        }                                                                                          \
    } while (false)
