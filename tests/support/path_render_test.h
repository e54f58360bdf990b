// A fixture for the path tracer's GPU tests: a context with validation on, whose messages fail the test,
// and a render that also fails on non-finite samples (the path tracer counts them). Header-only so that
// every test binary can use it.
#pragma once

#include <cstdint>

#include <gtest/gtest.h>

#include "gpu/vulkan_context.h"
#include "packed/packed_scene.h"
#include "render/renderer.h"

namespace rs::test {

class PathRenderTest : public ::testing::Test {
protected:
    VulkanContext context{ContextOptions{true, std::nullopt}};
    void TearDown() override { EXPECT_EQ(context.validation_messages(), 0u) << "Vulkan validation messages"; }

    Image render(const PackedScene& packed, const gpu::FrameParams& frame, std::uint32_t spp)
    {
        Renderer renderer(context, packed, "path", frame);
        renderer.add_samples(spp);
        EXPECT_EQ(renderer.counts().nonfinite_samples, 0u);
        return renderer.mean();
    }
};

} // namespace rs::test
