#include "render/reference_renderer.h"

#include "brick/brick.h"
#include "filters/voxel_policy.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

namespace vdbmarch::render {

using openvdb::Vec3d;

io::Image renderReference(const openvdb::FloatGrid& grid,
                          const FrameGeometry& g,
                          const filters::FilterConfig& config,
                          const TransferFunction& tf,
                          const McShading& shading,
                          double tauMax,
                          const ModePlan& mode,
                          ReferenceCounts* counts) {
    io::Image image;
    image.width = g.width;
    image.height = g.height;
    image.rgba.assign(static_cast<std::size_t>(g.width) * g.height * 4, 0.0f);
    image.depth.assign(static_cast<std::size_t>(g.width) * g.height,
                       std::numeric_limits<float>::infinity());
    const double depthTau = mode.depthTau();

    // The region sampled (the device's too, brick/brick.h), relative to the frame origin.
    const openvdb::CoordBBox cells = brick::sampledRegion(grid, config.lo, config.hi);
    if (cells.empty())
        return image;
    const Vec3d boxLo = (cells.min() - g.origin).asVec3d();
    const Vec3d boxHi = (cells.max() + openvdb::Coord(1) - g.origin).asVec3d();
    const filters::TfTable table{tf.table.data(), tf.lo, 1.0 / (tf.hi - tf.lo), tf.size()};
    const int n = config.taps();
    std::atomic<std::uint64_t> sampleCount{0};

    tbb::parallel_for(
        tbb::blocked_range<int>(0, g.height), [&](const tbb::blocked_range<int>& rows) {
            openvdb::FloatGrid::ConstAccessor acc = grid.getConstAccessor();
            const openvdb::Coord O = g.origin;
            // The voxel policy the bricks apply (filters/voxel_policy.h).
            const float nan = filters::nanReplacement(grid.background());
            auto fetch = [&](int i, int j, int k) {
                return static_cast<double>(filters::sanitizeVoxel(
                    acc.getValue(openvdb::Coord(i + O.x(), j + O.y(), k + O.z())), nan));
            };
            std::uint64_t localSamples = 0;
            for (int py = rows.begin(); py != rows.end(); ++py) {
                for (int px = 0; px < g.width; ++px) {
                    Vec3d o, d;
                    g.ray(px, py, o, d);
                    const int axis = g.axisAt(px, py);
                    if (std::abs(d[axis]) < 1e-12)
                        continue;
                    // Slab test against the sampled region.
                    double t0 = g.tnear, t1 = g.tfar;
                    bool miss = false;
                    for (int a = 0; a < 3; ++a) {
                        if (d[a] != 0.0) {
                            const double ta = (boxLo[a] - o[a]) / d[a],
                                         tb = (boxHi[a] - o[a]) / d[a];
                            t0 = std::max(t0, std::min(ta, tb));
                            t1 = std::min(t1, std::max(ta, tb));
                        } else if (o[a] < boxLo[a] || o[a] >= boxHi[a]) {
                            miss = true;
                        }
                    }
                    if (miss || !(t0 <= t1))
                        continue;
                    const double s0 = o[axis] + t0 * d[axis], s1 = o[axis] + t1 * d[axis];
                    const long kLo =
                        static_cast<long>(std::floor((std::min(s0, s1) - g.c0) / g.dz)) - 1;
                    const long kHi =
                        static_cast<long>(std::ceil((std::max(s0, s1) - g.c0) / g.dz)) + 1;
                    const long step = d[axis] > 0.0 ? 1 : -1;
                    const double len = g.dz * d.length() / std::abs(d[axis]);
                    Vec3d view = -(g.indexToWorld * d);
                    view.normalize();
                    double C[3] = {0.0, 0.0, 0.0};
                    double tau = 0.0;
                    double alpha = -1.0;  // mip and iso: the pixel's alpha once set
                    double depth = std::numeric_limits<double>::infinity();
                    // mip: the largest value so far; iso: the previous sample.
                    bool havePrev = false;
                    long prevK = 0;
                    double prevV = 0.0, prevG[3] = {0.0, 0.0, 0.0};
                    for (long k = step > 0 ? kLo : kHi; k >= kLo && k <= kHi; k += step) {
                        const double s = g.c0 + static_cast<double>(k) * g.dz;
                        const double t = (s - o[axis]) / d[axis];
                        if (t < g.tnear || t > g.tfar)
                            continue;
                        Vec3d p = o + d * t;
                        p[axis] = s;
                        if (p.x() < boxLo.x() || p.y() < boxLo.y() || p.z() < boxLo.z() ||
                            p.x() >= boxHi.x() || p.y() >= boxHi.y() || p.z() >= boxHi.z()) {
                            continue;
                        }
                        ++localSamples;
                        double taps[8 * 8 * 8], f[3], rgbs[4];
                        int cell[3];
                        for (int a = 0; a < 3; ++a) {
                            const double fl = std::floor(p[a]);
                            cell[a] = static_cast<int>(fl);
                            f[a] = p[a] - fl;
                        }
                        filters::gatherTaps<double>(fetch, cell[0], cell[1], cell[2], config.lo, n,
                                                    taps);
                        if (mode.mode == RenderMode::Mip) {
                            const double v = filters::valueFromTaps(config, taps, f, shading, axis);
                            if (!havePrev || v > prevV || std::isnan(prevV)) {
                                double rgba[4];
                                filters::mipColour(table, mode.mipAlphaScale, v, rgba);
                                C[0] = rgba[0];
                                C[1] = rgba[1];
                                C[2] = rgba[2];
                                alpha = rgba[3];
                                depth = t;
                                prevV = v;
                                havePrev = true;
                            }
                            continue;
                        }
                        if (mode.mode == RenderMode::Iso) {
                            double gk[3];
                            const double v = filters::valueFromTaps(config, taps, f, shading, axis);
                            filters::gradientFromTaps(config, taps, f, gk, axis);
                            if (!filters::isoInside(v, mode.isovalue, mode.insideSign)) {
                                havePrev = true;
                                prevK = k;
                                prevV = v;
                                std::copy_n(gk, 3, prevG);
                                continue;
                            }
                            // The previous plane's sample: the one taken, or (before the
                            // sampled region) one of background taps, as on the device.
                            const double sp = g.c0 + static_cast<double>(k - step) * g.dz;
                            const double tp = (sp - o[axis]) / d[axis];
                            Vec3d pp = o + d * tp;
                            pp[axis] = sp;
                            if (!havePrev || prevK != k - step) {
                                double bg[8 * 8 * 8], fp[3];
                                std::fill_n(bg, n * n * n, mode.background);
                                for (int a = 0; a < 3; ++a)
                                    fp[a] = pp[a] - std::floor(pp[a]);
                                prevV = filters::valueFromTaps(config, bg, fp, shading, axis);
                                filters::gradientFromTaps(config, bg, fp, prevG, axis);
                            }
                            const double w = filters::isoWeight(prevV, v, mode.isovalue);
                            double ph[3], gh[3], base[4], rgb[3];
                            for (int a = 0; a < 3; ++a) {
                                ph[a] = pp[a] + w * (p[a] - pp[a]);
                                gh[a] = prevG[a] + w * (gk[a] - prevG[a]);
                            }
                            filters::tfLookup(table, mode.isovalue, base);
                            filters::shadeSurface(shading, gh, mode.insideSign, ph,
                                                  view.asPointer(), base, rgb);
                            std::copy_n(rgb, 3, C);
                            alpha = 1.0;
                            depth = tp + w * (t - tp);
                            break;
                        }
                        filters::classify(config, taps, f, table, shading, view.asPointer(), rgbs,
                                          axis);
                        const double od = rgbs[3] * len;
                        if (od > 0.0) {
                            const double w = std::exp(-tau) * -std::expm1(-od);
                            C[0] += w * rgbs[0];
                            C[1] += w * rgbs[1];
                            C[2] += w * rgbs[2];
                            tau += od;
                        }
                        if (!std::isfinite(depth) && tau >= depthTau)
                            depth = t;
                        if (tau > tauMax)
                            break;
                    }
                    float* out = image.pixel(px, py);
                    out[0] = static_cast<float>(C[0]);
                    out[1] = static_cast<float>(C[1]);
                    out[2] = static_cast<float>(C[2]);
                    out[3] = static_cast<float>(
                        mode.mode == RenderMode::Dvr ? -std::expm1(-tau) : std::max(alpha, 0.0));
                    if (mode.mode == RenderMode::Mip && !(alpha > 0.0))
                        depth = std::numeric_limits<double>::infinity();
                    image.depth[static_cast<std::size_t>(py) * g.width + px] =
                        static_cast<float>(depth);
                }
            }
            sampleCount += localSamples;
        });
    if (counts)
        counts->samples = sampleCount.load();
    return image;
}

}  // namespace vdbmarch::render
