// Each filter configuration evaluated by the OpenCL device equals the C++ reference compiled
// from the same shared source (float), at random positions of a random block.
#include "device/frame_shared.h"
#include "device/opencl.h"
#include "filters/filter.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <string>

using namespace vdbmarch;

namespace {

void deviceEqualsTheCppReference(unsigned seed) {
    std::mt19937 rng(seed);
    const int dim = 16;
    std::vector<float> block(dim * dim * dim);
    std::uniform_real_distribution<float> value(0.0f, 1.0f);
    for (float& v : block)
        v = value(rng);
    // Transfer function: 8 entries over [0, 1], colour varying, sigma rising.
    std::vector<float> table;
    for (int i = 0; i < 8; ++i) {
        const float u = i / 7.0f;
        table.insert(table.end(), {u, 1.0f - u, 0.5f, 0.2f + 2.0f * u});
    }
    McFrame frame{};
    frame.tfLo = 0.0f;
    frame.tfScale = 1.0f;
    frame.tfSize = 8;
    McShading& sh = frame.shading;
    const float g2w[12] = {1, 0, 0, 0, 0, 0.5f, 0, 0, 0, 0, 2, 0};
    std::copy(g2w, g2w + 12, sh.gradToWorld);
    sh.light[0] = 0.48f;
    sh.light[1] = 0.6f;
    sh.light[2] = 0.64f;
    sh.light[3] = 1.0f;
    sh.ka = 0.3f;
    sh.kd = 0.7f;
    sh.ks = 0.4f;
    sh.shininess = 20.0f;
    sh.minGradient = 1e-6f;
    sh.aoStrength = 0.8f;
    sh.bilateralRangeK = 20.0f;
    const float view[4] = {0.0f, 0.6f, 0.8f, 0.0f};

    device::Context& ctx = *test::openclContext();
    // Every row of the filter table, the filters only tests select included.
    for (const auto& info : filters::filterTable()) {
        for (filters::Shading shading : {filters::Shading::Auto, filters::Shading::Phong}) {
            const filters::FilterConfig config =
                filters::configureFilters(info.kind, shading, false, 2);
            // Positions whose taps stay inside the block.
            std::uniform_real_distribution<float> pos(
                static_cast<float>(config.lo), static_cast<float>(dim - config.hi - 1) - 1e-3f);
            const int count = 256;
            std::vector<cl_float4> positions(count);
            for (auto& p : positions)
                p = {{pos(rng), pos(rng), pos(rng), 0.0f}};
            cl::Program& program =
                test::programCache()->get(config.programOptions(), device::ProgramFile::Probes);
            cl::Kernel kernel(program, "mc_probe_classify");
            cl::Buffer vox(ctx.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, block.size() * 4,
                           block.data());
            cl::Buffer posBuf(ctx.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                              positions.size() * sizeof(cl_float4), positions.data());
            cl::Buffer frameBuf(ctx.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                                sizeof(McFrame), &frame);
            cl::Buffer tfBuf(ctx.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                             table.size() * 4, table.data());
            cl::Buffer out(ctx.context(), CL_MEM_WRITE_ONLY, count * sizeof(cl_float4));
            kernel.setArg(0, vox);
            kernel.setArg(1, dim);
            kernel.setArg(2, posBuf);
            kernel.setArg(3, frameBuf);
            kernel.setArg(4, tfBuf);
            kernel.setArg(5, cl_float4{{view[0], view[1], view[2], view[3]}});
            kernel.setArg(6, out);
            ctx.queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(count));
            std::vector<cl_float4> result(count);
            ctx.queue().enqueueReadBuffer(out, CL_TRUE, 0, count * sizeof(cl_float4),
                                          result.data());

            const filters::TfTable tf{table.data(), 0.0, 1.0, 8};
            const int n = config.taps();
            double worst = 0.0;
            for (int i = 0; i < count; ++i) {
                float taps[8 * 8 * 8], f[3];
                int cell[3];
                for (int a = 0; a < 3; ++a) {
                    const float fl = std::floor(positions[i].s[a]);
                    cell[a] = static_cast<int>(fl);
                    f[a] = positions[i].s[a] - fl;
                }
                filters::gatherTaps<float>(
                    [&](int x, int y, int z) { return block[(z * dim + y) * dim + x]; }, cell[0],
                    cell[1], cell[2], config.lo, n, taps);
                float rgbs[4];
                filters::classify(config, taps, f, tf, sh, view, rgbs);
                for (int c = 0; c < 4; ++c) {
                    const double diff = std::abs(static_cast<double>(result[i].s[c]) - rgbs[c]);
                    worst = std::max(worst, diff / std::max(1.0, std::abs(double(rgbs[c]))));
                }
            }
            // The same float code; only the device's exp/pow/sqrt may differ in the last bits,
            // and the specular pow(x, 20) multiplies a last-bit difference by up to 20.
            EXPECT_LE(worst, 1e-5) << info.name << " shading " << static_cast<int>(shading);
        }
    }
}

TEST(FiltersCl, DeviceEqualsTheCppReference) {
    MC_REQUIRE_OPENCL();
    for (const unsigned seed : test::seeds({1})) {
        SCOPED_TRACE("seed " + std::to_string(seed));
        deviceEqualsTheCppReference(seed);
    }
}

TEST(FiltersCl, TheProbesAreAProgramOfTheirOwn) {
    MC_REQUIRE_OPENCL();
    // The program a render builds holds the kernels it launches and no test probe; the probes
    // come from device/kernels/probes.cl, built with the same options.
    const std::string options =
        filters::configureFilters(filters::FilterKind::CatmullRom, filters::Shading::Auto, false, 2)
            .programOptions();
    const std::string render =
        test::programCache()->get(options).getInfo<CL_PROGRAM_KERNEL_NAMES>();
    const std::string probes = test::programCache()
                                   ->get(options, device::ProgramFile::Probes)
                                   .getInfo<CL_PROGRAM_KERNEL_NAMES>();
    for (const char* kernel :
         {"mc_render_direct", "mc_render_lockstep", "mc_render_march", "mc_stopped_tiles"}) {
        EXPECT_NE(render.find(kernel), std::string::npos) << kernel << " in " << render;
    }
    EXPECT_EQ(render.find("mc_probe"), std::string::npos) << render;
    EXPECT_NE(probes.find("mc_probe_classify"), std::string::npos) << probes;
    EXPECT_NE(probes.find("mc_probe_exp"), std::string::npos) << probes;
    EXPECT_EQ(probes.find("mc_render"), std::string::npos) << probes;
}

}  // namespace
