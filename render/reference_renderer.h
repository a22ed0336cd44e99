// The C++ reference renderer: the same emission-absorption model and the same samples as the
// device (slice-aligned planes of render/frame.h), in double precision, without bricks or
// OpenCL, reading voxels straight from the VDB tree. Tests use it as the independent check of
// the device path.
#pragma once

#include "filters/filter.h"
#include "io/image.h"
#include "render/frame.h"
#include "render/modes.h"
#include "render/transfer_function.h"

#include <openvdb/openvdb.h>

namespace vdbmarch::render {

struct ReferenceCounts {
    std::uint64_t samples = 0;  ///< samples that read the field (inside the active region)
};

/// Renders `grid` as seen by `geometry` in `mode` (dvr by default). `tauMax` is the optical
/// depth at which a dvr ray stops (infinity: never). Multithreaded over rows (oneTBB). The
/// image has the depth channel of the mode (render/modes.h).
io::Image renderReference(const openvdb::FloatGrid& grid,
                          const FrameGeometry& geometry,
                          const filters::FilterConfig& config,
                          const TransferFunction& tf,
                          const McShading& shading,
                          double tauMax,
                          const ModePlan& mode = ModePlan{},
                          ReferenceCounts* counts = nullptr);

}  // namespace vdbmarch::render
