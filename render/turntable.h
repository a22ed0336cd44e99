// Turntable: the cameras of an orbit around the volume, for `render --frames N --orbit DEG`.
// The frames share one Renderer, so bricks stay resident between them.
#pragma once

#include "render/camera.h"

#include <openvdb/openvdb.h>

#include <vector>

namespace vdbmarch::render {

/// `frames` cameras: the first is `first` resolved against the volume's world bounds; camera i
/// is that camera turned by i * degrees / frames about the axis through the pivot (the
/// --lookat point, else the centre of the bounds) along the first camera's up axis. Each is
/// given as settings with --translate, --lookat and --up, so it prints and reproduces exactly.
/// Throws InputError for frames < 1 or a non-finite angle.
std::vector<CameraSettings> orbitCameras(const CameraSettings& first,
                                         const openvdb::BBoxd& worldBounds,
                                         int frames,
                                         double degrees);

/// The same around a grid's active voxels (the bounds the renderer frames by default).
std::vector<CameraSettings> orbitCameras(const CameraSettings& first,
                                         const openvdb::FloatGrid& grid,
                                         int frames,
                                         double degrees);

}  // namespace vdbmarch::render
