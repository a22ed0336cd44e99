// Front-to-back order of bricks as layers: no ray crosses two bricks of one layer, and along
// every ray the layers of the bricks it crosses increase. A layer can then be rendered in one
// launch without two work-items compositing the same pixel, and layers run in increasing order.
#pragma once

#include "brick/brick.h"

#include <openvdb/openvdb.h>

#include <cstdint>
#include <vector>

namespace vdbmarch::brick {

using Layers = std::vector<std::vector<std::uint32_t>>;  ///< brick indices per layer

/// Perspective camera with the eye at `eyeIndex` (absolute index space: the eye of the kernels'
/// float rays, render::frameLayers). With e the brick whose half-open core holds the eye,
/// clamped to the key bounds, a brick's layer is |i - e.i| + |j - e.j| + |k - e.k|. On each
/// axis a ray's samples lie on its direction's side of the eye and move monotonically, so each
/// change of brick along a ray raises that sum (docs/ARCHITECTURE.md, "Front to back").
Layers layersFromEye(const BrickSet& set, const openvdb::Vec3d& eyeIndex);

/// Orthographic camera looking along `dirIndex` (index space): the layer is the sum over the
/// axes of the brick's rank along the direction's sign on that axis (0 where it is zero).
Layers layersAlongDirection(const BrickSet& set, const openvdb::Vec3d& dirIndex);

}  // namespace vdbmarch::brick
