#include "render/turntable.h"

#include "base/errors.h"
#include "render/frame.h"

#include <cmath>

namespace vdbmarch::render {

std::vector<CameraSettings> orbitCameras(const CameraSettings& first,
                                         const openvdb::BBoxd& worldBounds,
                                         int frames,
                                         double degrees) {
    if (frames < 1)
        MC_THROW(InputError, "--frames ", frames, " must be at least 1");
    if (!std::isfinite(degrees))
        MC_THROW(InputError, "--orbit ", degrees, " is not a finite angle in degrees");
    const Camera start = resolveCamera(first, worldBounds);
    const openvdb::Vec3d pivot = first.lookat ? *first.lookat : worldBounds.getCenter();
    // The view direction at the start, kept through the orbit (the eye may look past the pivot
    // when --rotate aimed it elsewhere).
    const openvdb::Vec3d forward = -start.back;
    const double distance = (pivot - start.eye).dot(forward);
    const openvdb::Vec3d aim = start.eye + forward * (distance > 0.0 ? distance : 1.0);
    std::vector<CameraSettings> out;
    for (int i = 0; i < frames; ++i) {
        const double a = openvdb::math::pi<double>() / 180.0 * degrees * i / frames;
        // Rotation about the up axis through the pivot (Rodrigues' formula).
        const openvdb::Vec3d k = start.upAxis;
        auto turn = [&](const openvdb::Vec3d& v) {
            return v * std::cos(a) + k.cross(v) * std::sin(a) + k * k.dot(v) * (1 - std::cos(a));
        };
        CameraSettings c = first;
        c.rotate.reset();
        c.translate = pivot + turn(start.eye - pivot);
        c.lookat = pivot + turn(aim - pivot);
        c.up = start.upAxis;
        out.push_back(c);
    }
    return out;
}

std::vector<CameraSettings> orbitCameras(const CameraSettings& first,
                                         const openvdb::FloatGrid& grid,
                                         int frames,
                                         double degrees) {
    return orbitCameras(first, worldBounds(grid.transform(), grid.evalActiveVoxelBoundingBox()),
                        frames, degrees);
}

}  // namespace vdbmarch::render
