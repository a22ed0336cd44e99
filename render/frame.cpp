#include "render/frame.h"

#include "base/errors.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vdbmarch::render {

using openvdb::Vec3d;

openvdb::Coord frameOrigin(const openvdb::CoordBBox& box) {
    if (box.empty())
        return openvdb::Coord(0);
    openvdb::Coord c;
    for (int a = 0; a < 3; ++a) {
        c[a] = static_cast<int>((static_cast<std::int64_t>(box.min()[a]) + box.max()[a]) / 2);
    }
    return c;
}

openvdb::BBoxd worldBounds(const openvdb::math::Transform& transform,
                           const openvdb::CoordBBox& indexBox) {
    openvdb::BBoxd out;
    if (indexBox.empty())
        return out;
    const Vec3d lo = indexBox.min().asVec3d() - Vec3d(0.5);
    const Vec3d hi = indexBox.max().asVec3d() + Vec3d(0.5);
    for (int i = 0; i < 8; ++i) {
        const Vec3d p((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(),
                      (i & 4) ? hi.z() : lo.z());
        out.expand(transform.indexToWorld(p));
    }
    return out;
}

FrameGeometry makeFrameGeometry(const Camera& camera,
                                const openvdb::math::Transform& transform,
                                const openvdb::Coord& origin,
                                double step) {
    if (!transform.isLinear()) {
        MC_THROW(InputError, "the grid's transform (", transform.mapType(),
                 ") is not linear; vdbmarch renders grids with affine transforms");
    }
    if (!(step > 0.0) || !std::isfinite(step)) {
        MC_THROW(InputError, "--step ", step, " must be a positive number of voxels");
    }
    FrameGeometry g;
    g.width = camera.width;
    g.height = camera.height;
    g.orthographic = camera.orthographic;
    g.origin = origin;
    g.dz = step;
    g.c0 = 0.0;
    g.tnear = camera.nearDepth;
    g.tfar = camera.farDepth;

    // The world ray is affine in (x, y); so is its image under the affine world-to-index map.
    const openvdb::math::MapBase& map = *transform.baseMap();
    const Vec3d originIndex = origin.asVec3d();
    auto toIndexPoint = [&](const Vec3d& w) { return map.applyInverseMap(w) - originIndex; };
    auto toIndexDir = [&](const Vec3d& w) { return map.applyInverseJacobian(w); };
    Vec3d oA, dA, oX, dX, oY, dY;
    camera.ray(0.0, 0.0, oA, dA);
    camera.ray(1.0, 0.0, oX, dX);
    camera.ray(0.0, 1.0, oY, dY);
    g.o0 = toIndexPoint(oA);
    g.ou = toIndexPoint(oX) - g.o0;
    g.ov = toIndexPoint(oY) - g.o0;
    g.d0 = toIndexDir(dA);
    g.du = toIndexDir(dX) - g.d0;
    g.dv = toIndexDir(dY) - g.d0;
    if (camera.orthographic) {  // exactly constant directions
        g.du = Vec3d(0.0);
        g.dv = Vec3d(0.0);
    } else {
        g.ou = Vec3d(0.0);
        g.ov = Vec3d(0.0);
    }
    for (int c = 0; c < 3; ++c) {
        Vec3d e(0.0);
        e[c] = 1.0;
        const Vec3d toWorld = map.applyJacobian(e), toIndex = map.applyInverseJacobian(e);
        for (int r = 0; r < 3; ++r) {
            g.indexToWorld[r][c] = toWorld[r];
            g.worldToIndex[r][c] = toIndex[r];
        }
    }

    g.axisBlocksX = (g.width + MC_AXIS_BLOCK - 1) / MC_AXIS_BLOCK;
    g.axisBlocksY = (g.height + MC_AXIS_BLOCK - 1) / MC_AXIS_BLOCK;
    g.axes.resize(static_cast<std::size_t>(g.axisBlocksX) * g.axisBlocksY);
    for (int by = 0; by < g.axisBlocksY; ++by) {
        for (int bx = 0; bx < g.axisBlocksX; ++bx) {
            // Centre ray of the block, clipped to the image.
            const double cx =
                0.5 * (bx * MC_AXIS_BLOCK + std::min(g.width, (bx + 1) * MC_AXIS_BLOCK));
            const double cy =
                0.5 * (by * MC_AXIS_BLOCK + std::min(g.height, (by + 1) * MC_AXIS_BLOCK));
            const Vec3d d = g.d0 + g.du * cx + g.dv * cy;
            int axis = 0;
            for (int a = 1; a < 3; ++a) {
                if (std::abs(d[a]) > std::abs(d[axis]))
                    axis = a;
            }
            g.axes[static_cast<std::size_t>(by) * g.axisBlocksX + bx] =
                static_cast<std::uint8_t>(axis);
        }
    }
    return g;
}

PixelRect projectBox(const Camera& camera,
                     const openvdb::math::Transform& transform,
                     const openvdb::BBoxd& box) {
    PixelRect full{0, 0, camera.width, camera.height};
    double x0 = std::numeric_limits<double>::max(), y0 = x0;
    double x1 = std::numeric_limits<double>::lowest(), y1 = x1;
    double zmin = x0, zmax = x1;
    for (int i = 0; i < 8; ++i) {
        const Vec3d p((i & 1) ? box.max().x() : box.min().x(),
                      (i & 2) ? box.max().y() : box.min().y(),
                      (i & 4) ? box.max().z() : box.min().z());
        const Vec3d w = transform.indexToWorld(p);
        const Vec3d v = w - camera.eye;
        const double depth = -v.dot(camera.back);
        zmin = std::min(zmin, depth);
        zmax = std::max(zmax, depth);
        if (!camera.orthographic && depth <= 0.0) {
            // A corner at or behind the eye plane: the projection is unbounded.
            x0 = y0 = std::numeric_limits<double>::lowest();
            x1 = y1 = std::numeric_limits<double>::max();
            continue;
        }
        const Vec3d s = camera.project(w);
        x0 = std::min(x0, s.x());
        x1 = std::max(x1, s.x());
        y0 = std::min(y0, s.y());
        y1 = std::max(y1, s.y());
    }
    if (zmax < camera.nearDepth || zmin > camera.farDepth)
        return PixelRect{};
    PixelRect r;
    auto clampi = [](double v, int lo, int hi) {
        return static_cast<int>(std::clamp(v, static_cast<double>(lo), static_cast<double>(hi)));
    };
    // One pixel of margin against rounding: the ownership test decides exactly.
    r.x0 = clampi(std::floor(x0) - 1.0, 0, full.x1);
    r.y0 = clampi(std::floor(y0) - 1.0, 0, full.y1);
    r.x1 = clampi(std::ceil(x1) + 1.0, 0, full.x1);
    r.y1 = clampi(std::ceil(y1) + 1.0, 0, full.y1);
    return r;
}

int tileDirection(const FrameGeometry& g, int tileX, int tileY, int tile, int axis) {
    int sign = 0;
    for (int c = 0; c < 4; ++c) {
        Vec3d o, d;
        g.ray(tileX + (c & 1) * (tile - 1), tileY + (c >> 1) * (tile - 1), o, d);
        // The same bound as the kernels' parallel-ray test, with room for float rounding.
        if (!(std::abs(d[axis]) >= 1e-6 * d.length()))
            return 0;
        const int s = d[axis] > 0.0 ? 1 : -1;
        if (sign != 0 && s != sign)
            return 0;
        sign = s;
    }
    return sign;
}

MarchWindow marchWindow(const FrameGeometry& g,
                        int tileX,
                        int tileY,
                        int tile,
                        int axis,
                        const openvdb::Coord& coreMin,
                        int brickSize,
                        int lo,
                        int hi) {
    const int fastAxis = axis == 0 ? 1 : 0, slowAxis = axis == 2 ? 1 : 2;
    const int dim = brickSize + lo + hi;
    const double blockLoA = coreMin[axis] - lo;
    Vec3d o[4], d[4];
    for (int c = 0; c < 4; ++c) {
        g.ray(tileX + (c & 1) * (tile - 1), tileY + (c >> 1) * (tile - 1), o[c], d[c]);
    }
    MarchWindow w;
    int* out[2] = {&w.fast, &w.slow};
    const int axes[2] = {fastAxis, slowAxis};
    for (int q = 0; q < 2; ++q) {
        const int b = axes[q];
        int widest = 0;
        // The window of slice j is convex in j, so the first and last slices bound it.
        for (int j : {0, dim - 1}) {
            const double sLo = j + blockLoA - hi, sHi = j + blockLoA + lo + 1;
            double mn = 1e300, mx = -1e300;
            for (int c = 0; c < 4; ++c) {
                for (double sv : {sLo, sHi}) {
                    const double p = o[c][b] + (sv - o[c][axis]) * d[c][b] / d[c][axis];
                    mn = std::min(mn, p);
                    mx = std::max(mx, p);
                }
            }
            // One voxel of slack for the kernel's float evaluation of the same bound.
            const double span = std::floor(mx) - std::floor(mn) + (lo + hi + 1) + 1;
            widest = std::max(widest, static_cast<int>(std::min<double>(span, dim)));
        }
        *out[q] = widest;
    }
    return w;
}

McFrame toDeviceFrame(const FrameGeometry& g, int tile, float tauMax) {
    McFrame f{};
    auto put = [](float* dst, const Vec3d& v) {
        for (int a = 0; a < 3; ++a)
            dst[a] = static_cast<float>(v[a]);
        dst[3] = 0.0f;
    };
    put(f.o0, g.o0);
    put(f.ou, g.ou);
    put(f.ov, g.ov);
    put(f.d0, g.d0);
    put(f.du, g.du);
    put(f.dv, g.dv);
    f.width = g.width;
    f.height = g.height;
    f.tile = tile;
    f.axisBlocksX = g.axisBlocksX;
    f.tnear = static_cast<float>(g.tnear);
    f.tfar = static_cast<float>(std::min(g.tfar, 3.0e38));
    f.dz = static_cast<float>(g.dz);
    f.c0 = static_cast<float>(g.c0);
    f.tauMax = tauMax;
    return f;
}

namespace {
// A bound on the distance between a sample's float position (mc_sample_position of the
// McFrame's rays) and the point of its pixel's exact ray at the same t, in index voxels, for
// positions relative to O of magnitude at most `extent`: a few roundings of the eye, the
// direction, t and the position's sum, each at most 2^-24 of the largest magnitude involved.
double floatPositionError(double extent) {
    return std::ldexp(std::max(extent, 1.0), -20);
}

double frobenius(const openvdb::math::Mat3d& m) {
    double sum = 0.0;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            sum += m[r][c] * m[r][c];
    return std::sqrt(sum);
}
}  // namespace

PixelRect brickPixels(const Camera& camera,
                      const openvdb::math::Transform& transform,
                      const FrameGeometry& g,
                      const openvdb::CoordBBox& owned) {
    if (owned.empty())
        return PixelRect{};
    const McFrame f = toDeviceFrame(g, MC_AXIS_BLOCK, 0.0f);
    Vec3d lo, hi, eye;  // relative to O
    double extent = 0.0;
    for (int a = 0; a < 3; ++a) {
        lo[a] = owned.min()[a] - g.origin[a];
        hi[a] = owned.max()[a] + 1.0 - g.origin[a];
        eye[a] = f.o0[a];
        extent = std::max({extent, std::abs(lo[a]), std::abs(hi[a]), std::abs(eye[a])});
    }
    const double error = floatPositionError(extent);
    if (!g.orthographic) {
        // How far a position error of `error` voxels at distance r from the eye moves its
        // projection: at most cond(M) error / r in angle (M the index-to-world map), times the
        // derivative of the tangent at the image's corners, times pixels per unit of tangent.
        const double cond = frobenius(g.indexToWorld) * frobenius(g.worldToIndex);
        const double corner =
            1.0 + camera.halfWidth * camera.halfWidth + camera.halfHeight * camera.halfHeight;
        const double pixelsPerTangent = std::max(camera.width / (2.0 * camera.halfWidth),
                                                 camera.height / (2.0 * camera.halfHeight));
        const double nearEye = std::max(1.0, cond * error * corner * pixelsPerTangent);
        double distance = 0.0;  // from the float eye to the box, largest over the axes
        for (int a = 0; a < 3; ++a)
            distance = std::max({distance, lo[a] - eye[a], eye[a] - hi[a]});
        if (distance < nearEye)
            return PixelRect{0, 0, camera.width, camera.height};
    }
    // Beyond that a sample's exact point lies in the box grown by the error, whose projection
    // moves by under the one pixel of margin projectBox adds. The kernels clip t at near and
    // far rounded to float.
    Camera widened = camera;
    widened.nearDepth = camera.nearDepth * (1.0 - std::ldexp(1.0, -20));
    widened.farDepth = camera.farDepth * (1.0 + std::ldexp(1.0, -20));
    const Vec3d grow(error);
    const Vec3d absLo = lo + g.origin.asVec3d() - grow, absHi = hi + g.origin.asVec3d() + grow;
    return projectBox(widened, transform, openvdb::BBoxd(absLo, absHi));
}

brick::Layers frameLayers(const FrameGeometry& g, const brick::BrickSet& set) {
    const McFrame f = toDeviceFrame(g, MC_AXIS_BLOCK, 0.0f);
    float o[3], d[3];
    // Perspective: every ray starts at this o (ou = ov = 0); orthographic: every ray has this d
    // (du = dv = 0).
    mc_frame_ray(&f, 0, 0, o, d);
    if (g.orthographic)
        return brick::layersAlongDirection(set, Vec3d(d[0], d[1], d[2]));
    return brick::layersFromEye(set, g.origin.asVec3d() + Vec3d(o[0], o[1], o[2]));
}

}  // namespace vdbmarch::render
