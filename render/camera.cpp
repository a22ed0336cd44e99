#include "render/camera.h"

#include "base/errors.h"

#include <openvdb/math/Mat.h>

#include <charconv>
#include <cmath>
#include <sstream>

namespace vdbmarch::render {

using openvdb::Vec3d;

void Camera::ray(double x, double y, Vec3d& origin, Vec3d& dir) const {
    const double sx = (2.0 * x / width - 1.0) * halfWidth;
    const double sy = (1.0 - 2.0 * y / height) * halfHeight;
    if (orthographic) {
        origin = eye + right * sx + upAxis * sy;
        dir = -back;
    } else {
        origin = eye;
        dir = right * sx + upAxis * sy - back;
    }
}

Vec3d Camera::project(const Vec3d& world) const {
    const Vec3d v = world - eye;
    const double depth = -v.dot(back);
    double sx = v.dot(right), sy = v.dot(upAxis);
    if (!orthographic) {
        sx /= depth;
        sy /= depth;
    }
    return Vec3d((sx / halfWidth + 1.0) * 0.5 * width, (1.0 - sy / halfHeight) * 0.5 * height,
                 depth);
}

namespace {
// The shortest text that reads back as the same double (std::to_chars without a precision):
// short enough to read, exact enough to reproduce the frame bit for bit.
std::string shortest(double v) {
    char buf[32];
    const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}
}  // namespace

std::string Camera::asOptions() const {
    std::ostringstream s;
    auto num = [](double v) { return shortest(v); };
    auto vec = [&](const Vec3d& v) { s << num(v.x()) << "," << num(v.y()) << "," << num(v.z()); };
    s << "--camera " << (orthographic ? "ortho" : "persp") << " --res " << width << "x" << height
      << " --translate ";
    vec(eye);
    if (byLookat) {
        s << " --lookat ";
        vec(lookat);
        s << " --up ";
        vec(up);
    } else {
        s << " --rotate ";
        vec(rotateDegrees);
    }
    if (orthographic) {
        // resolveCamera halves the frame: doubling and halving are exact.
        s << " --frame " << num(2.0 * halfWidth);
    } else {
        s << " --fov " << num(fovDegrees);
    }
    s << " --near " << num(nearDepth) << " --far " << num(farDepth);
    return s.str();
}

namespace {
// Rotation about x, then y, then z (degrees): columns are the camera axes in world space.
void axesFromRotation(const Vec3d& degrees, Vec3d& right, Vec3d& up, Vec3d& back) {
    const double k = M_PI / 180.0;
    const openvdb::math::Mat3d rx =
        openvdb::math::rotation<openvdb::math::Mat3d>(openvdb::math::X_AXIS, degrees.x() * k);
    const openvdb::math::Mat3d ry =
        openvdb::math::rotation<openvdb::math::Mat3d>(openvdb::math::Y_AXIS, degrees.y() * k);
    const openvdb::math::Mat3d rz =
        openvdb::math::rotation<openvdb::math::Mat3d>(openvdb::math::Z_AXIS, degrees.z() * k);
    // OpenVDB matrices act on row vectors: v' = v * Rx * Ry * Rz applies x first.
    const openvdb::math::Mat3d m = rx * ry * rz;
    right = Vec3d(1, 0, 0) * m;
    up = Vec3d(0, 1, 0) * m;
    back = Vec3d(0, 0, 1) * m;
}

void axesLookingAt(const Vec3d& eye,
                   const Vec3d& target,
                   const Vec3d& upHint,
                   Vec3d& right,
                   Vec3d& up,
                   Vec3d& back) {
    back = eye - target;
    if (back.length() < 1e-300)
        MC_THROW(InputError, "--lookat point equals the camera position");
    back.normalize();
    right = upHint.cross(back);
    if (right.length() < 1e-12 * upHint.length() || upHint.length() == 0.0) {
        MC_THROW(InputError, "--up ", upHint, " is parallel to the view direction");
    }
    right.normalize();
    up = back.cross(right);
}
}  // namespace

Camera resolveCamera(const CameraSettings& s, const openvdb::BBoxd& worldBounds) {
    if (s.width < 1 || s.height < 1 || s.width > 65536 || s.height > 65536) {
        MC_THROW(InputError, "--res ", s.width, "x", s.height,
                 " is out of range (1 to 65536 pixels per side)");
    }
    if (!(s.fovDegrees > 0.0 && s.fovDegrees < 170.0)) {
        MC_THROW(InputError, "--fov ", s.fovDegrees, " is out of range (0 < fov < 170 degrees)");
    }
    if (!(s.nearDepth >= 0.0) || !(s.farDepth > s.nearDepth)) {
        MC_THROW(InputError, "--near ", s.nearDepth, " and --far ", s.farDepth,
                 " must satisfy 0 <= near < far");
    }
    if (!(s.frame >= 0.0) || !std::isfinite(s.frame)) {
        MC_THROW(InputError, "--frame ", s.frame, " must be a positive width in world units");
    }
    Camera c;
    c.orthographic = s.orthographic;
    c.width = s.width;
    c.height = s.height;
    c.nearDepth = s.nearDepth;
    c.farDepth = s.farDepth;
    c.fovDegrees = s.fovDegrees;
    const double aspect = static_cast<double>(s.height) / s.width;

    const bool empty = !worldBounds.isSorted();
    const Vec3d centre = empty ? Vec3d(0.0) : worldBounds.getCenter();
    const double radius = empty ? 1.0 : std::max(0.5 * worldBounds.extents().length(), 1e-9);

    const double tanHalf = std::tan(0.5 * s.fovDegrees * M_PI / 180.0);
    c.halfWidth = s.orthographic ? 0.5 * s.frame : tanHalf;
    if (s.orthographic && s.frame == 0.0) {
        // Frame the bounding sphere in the narrower image direction, with a small margin.
        c.halfWidth = 1.05 * radius * std::max(1.0, 1.0 / aspect);
    }
    c.halfHeight = c.halfWidth * aspect;

    // How far from the centre the eye must be for the bounding sphere to fill the view: the
    // sphere looks the same from every direction, so this holds for any orientation.
    auto framingDistance = [&] {
        if (s.orthographic)
            return 2.0 * radius + s.nearDepth;
        const double halfAngle = std::atan(std::min(c.halfWidth, c.halfHeight));
        return 1.05 * radius / std::sin(halfAngle);
    };

    if (s.translate) {
        c.eye = *s.translate;
        if (s.lookat) {
            axesLookingAt(c.eye, *s.lookat, s.up, c.right, c.upAxis, c.back);
            c.byLookat = true;
            c.lookat = *s.lookat;
            c.up = s.up;
        } else if (s.rotate) {
            axesFromRotation(*s.rotate, c.right, c.upAxis, c.back);
            c.rotateDegrees = *s.rotate;
        } else if ((c.eye - centre).length() > 1e-12 * radius) {
            axesLookingAt(c.eye, centre, s.up, c.right, c.upAxis, c.back);
            c.byLookat = true;
            c.lookat = centre;
            c.up = s.up;
        } else {
            axesFromRotation(Vec3d(0.0), c.right, c.upAxis, c.back);
        }
    } else if (s.lookat) {
        // vdb_render's meaning: the camera stands at the origin.
        c.eye = Vec3d(0.0);
        axesLookingAt(c.eye, *s.lookat, s.up, c.right, c.upAxis, c.back);
        c.byLookat = true;
        c.lookat = *s.lookat;
        c.up = s.up;
    } else {
        // No position: frame the volume, looking down the rotated -z (unrotated by default).
        // vdb_render would put the camera at the origin, which for a volume whose origin lies
        // inside it (a fire standing on its base) renders from within.
        const Vec3d degrees = s.rotate.value_or(Vec3d(0.0));
        axesFromRotation(degrees, c.right, c.upAxis, c.back);
        c.rotateDegrees = degrees;
        c.eye = centre + c.back * framingDistance();
    }
    return c;
}

}  // namespace vdbmarch::render
