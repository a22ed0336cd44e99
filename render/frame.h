// The geometry of one frame in index space, shared by the device renderer and the C++
// reference so that both take the same samples: the frame origin, the linear ray model, the
// sampling axis of each block of pixels, and the plane spacing. See device/frame_shared.h.
#pragma once

#include "brick/order.h"
#include "device/frame_shared.h"
#include "render/camera.h"

#include <openvdb/openvdb.h>

#include <cstdint>
#include <vector>

namespace vdbmarch::render {

struct FrameGeometry {
    int width = 0, height = 0;
    bool orthographic = false;
    openvdb::Coord origin;  ///< O: positions below are index space minus O
    // Ray of continuous pixel position (x, y): o0 + x ou + y ov, d0 + x du + y dv.
    openvdb::Vec3d o0, ou, ov, d0, du, dv;
    double tnear = 0.0, tfar = 0.0;
    double dz = 1.0;  ///< plane spacing in voxels
    double c0 = 0.0;  ///< plane k at c0 + k dz along the sampling axis
    int axisBlocksX = 0, axisBlocksY = 0;
    std::vector<std::uint8_t> axes;     ///< sampling axis per MC_AXIS_BLOCK^2 block of pixels
    openvdb::math::Mat3d indexToWorld;  ///< linear part, column form: world = M * index
    openvdb::math::Mat3d worldToIndex;  ///< its inverse

    void ray(int px, int py, openvdb::Vec3d& o, openvdb::Vec3d& d) const {
        const double x = px + 0.5, y = py + 0.5;
        o = o0 + ou * x + ov * y;
        d = d0 + du * x + dv * y;
    }
    int axisAt(int px, int py) const {
        return axes[static_cast<std::size_t>(py / MC_AXIS_BLOCK) * axisBlocksX +
                    px / MC_AXIS_BLOCK];
    }
};

/// Throws InputError for a non-linear (e.g. frustum) transform or a bad step.
FrameGeometry makeFrameGeometry(const Camera& camera,
                                const openvdb::math::Transform& transform,
                                const openvdb::Coord& origin,
                                double step);

/// A voxel near the centre of the grid's active bounding box (the frame origin O).
openvdb::Coord frameOrigin(const openvdb::CoordBBox& activeBox);

/// World bounding box of an index box (its voxel centres grown by half a voxel).
openvdb::BBoxd worldBounds(const openvdb::math::Transform& transform,
                           const openvdb::CoordBBox& indexBox);

/// Pixel rectangle [x0, x1) x [y0, y1) that can see the index box (conservative). Empty when
/// the box is outside the view.
struct PixelRect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    bool empty() const { return x1 <= x0 || y1 <= y0; }
};
PixelRect projectBox(const Camera& camera,
                     const openvdb::math::Transform& transform,
                     const openvdb::BBoxd& indexBox);

/// +1 or -1 when every ray of the tile (tile x tile pixels from (tileX, tileY)) runs that way
/// along `axis`, 0 when they do not all agree or one is nearly parallel to the planes. The ray
/// direction is affine in the pixel position, so the four corner rays decide.
int tileDirection(const FrameGeometry& g, int tileX, int tileY, int tile, int axis);

/// The ring window (voxels along the fast and slow axes) the march kernel needs for a tile in
/// the brick whose core starts at coreMin (relative to O): the footprint of the tile's corner
/// rays over the planes that use a slice, grown by the filter support (lo, hi), clamped to the
/// brick's block. Mirrors mc_render_march.
struct MarchWindow {
    int fast = 0, slow = 0;
};
MarchWindow marchWindow(const FrameGeometry& g,
                        int tileX,
                        int tileY,
                        int tile,
                        int axis,
                        const openvdb::Coord& coreMin,
                        int brickSize,
                        int lo,
                        int hi);

/// The McFrame of the device (float, relative to O).
McFrame toDeviceFrame(const FrameGeometry& g, int tile, float tauMax);

/// The pixels whose rays can take samples in the index cells `owned` (a brick's owned box), as
/// the kernels compute the samples: in float, from the McFrame of toDeviceFrame. projectBox of
/// the box grown by a bound on the float error of a sample's position, with near and far
/// widened by float rounding; the whole image where the kernels' float eye lies within a few
/// of those errors of the box, where a sample's float position no longer follows its pixel's
/// exact ray (with --near 0 the eye itself is a sample of every ray). Empty when no sample of
/// the frame can lie in the box.
PixelRect brickPixels(const Camera& camera,
                      const openvdb::math::Transform& transform,
                      const FrameGeometry& g,
                      const openvdb::CoordBBox& owned);

/// Front-to-back layers of `set` for the frame (brick/order.h), from the eye (perspective) or
/// the direction (orthographic) of the kernels' float rays (mc_frame_ray of the frame's
/// McFrame), so that along every ray as the kernels sample it the owning bricks' layers
/// strictly increase (docs/ARCHITECTURE.md, "Front to back").
brick::Layers frameLayers(const FrameGeometry& g, const brick::BrickSet& set);

}  // namespace vdbmarch::render
