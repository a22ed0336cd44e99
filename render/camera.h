// Cameras with the meaning of OpenVDB's vdb_render options: the camera looks down its -z axis;
// --rotate X,Y,Z applies rotations about x, then y, then z (degrees), --translate moves it,
// --lookat aims -z at a point with --up; perspective --fov is the horizontal field of view,
// orthographic --frame the horizontal frame width in world units; --near/--far are depths along
// the view axis. Pixel (0,0) is the top-left corner. One departure: --rotate without --translate
// frames the volume along the rotated view direction instead of placing the camera at the
// origin (see resolveCamera).
#pragma once

#include <openvdb/openvdb.h>

#include <optional>
#include <string>

namespace vdbmarch::render {

struct CameraSettings {
    bool orthographic = false;
    int width = 512;
    int height = 512;
    std::optional<openvdb::Vec3d> translate;
    std::optional<openvdb::Vec3d> rotate;  ///< degrees
    std::optional<openvdb::Vec3d> lookat;
    openvdb::Vec3d up{0.0, 1.0, 0.0};
    double fovDegrees = 44.8;  ///< horizontal
    double frame = 0.0;        ///< orthographic frame width; 0 frames the volume
    double nearDepth = 1e-3;
    double farDepth = 3.4e38;
};

/// A resolved camera in world space.
struct Camera {
    bool orthographic = false;
    int width = 0, height = 0;
    openvdb::Vec3d eye;
    openvdb::Vec3d right, upAxis, back;  ///< camera x, y, z axes in world space (orthonormal)
    double halfWidth = 0.0;              ///< screen half-width: tan(fov/2), or frame/2 for ortho
    double halfHeight = 0.0;             ///< halfWidth * height / width
    double nearDepth = 1e-3, farDepth = 3.4e38;
    // What defined the orientation and the field of view, kept so that asOptions reproduces
    // the camera bit for bit: the rotation, or the point looked at with the up vector.
    bool byLookat = false;
    openvdb::Vec3d rotateDegrees{0.0};
    openvdb::Vec3d lookat{0.0};
    openvdb::Vec3d up{0.0, 1.0, 0.0};
    double fovDegrees = 44.8;

    /// World ray through the continuous pixel position (x, y) (pixel centres at +0.5):
    /// origin and a direction whose component along the view axis is 1 (t = depth).
    void ray(double x, double y, openvdb::Vec3d& origin, openvdb::Vec3d& dir) const;

    /// Pixel coordinates (x, y) and depth of a world point.
    openvdb::Vec3d project(const openvdb::Vec3d& world) const;

    /// The camera as options that reproduce it bit for bit (--camera, --res, --translate,
    /// --rotate or --lookat and --up, --fov or --frame, --near, --far), each number in its
    /// shortest form that reads back as the same double (`44.8`, not `44.799999999999997`).
    std::string asOptions() const;
};

/// Resolves settings against the world bounding box of the volume. With no --translate,
/// --rotate or --lookat the camera frames the volume: it looks down -z at the box's centre from
/// far enough that the box's bounding sphere fits the view. With --rotate but no --translate it
/// frames the volume in the same way along the rotated -z: it looks at the box's centre from
/// the same distance. With --translate only, it looks at the centre of the box (as vdb_render
/// does); --lookat without --translate looks from the origin. Throws InputError for impossible
/// settings.
Camera resolveCamera(const CameraSettings& settings, const openvdb::BBoxd& worldBounds);

}  // namespace vdbmarch::render
