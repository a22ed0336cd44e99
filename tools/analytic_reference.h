// The reference image of a field known in closed form (the Marschner-Lobb function): the
// exact field, mapped through the render's transfer function, integrated along the render's
// own camera rays (render::FramePlan) in double precision with a fine midpoint quadrature.
// It never sees the voxels, the bricks or the renderer's sampling planes, so it measures the
// renderer's whole error: reconstruction filter plus step.
//
// Model (the continuous limit of the renderer's): along a ray, with extinction sigma(v) and
// colour rgb(v) from the transfer function and s the index-space path length,
//   C = integral of rgb * sigma * exp(-tau(s)) ds,  alpha = 1 - exp(-tau(end)).
// Each quadrature segment of length h is taken with its midpoint's sigma and rgb and
// composited exactly (T * (1 - exp(-sigma h)) * rgb), which is second order in h.
#pragma once

#include "io/image.h"
#include "render/renderer.h"

#include <openvdb/openvdb.h>

#include <functional>

namespace vdbmarch::tools {

struct AnalyticField {
    /// The field's value at a world position.
    std::function<double(const openvdb::Vec3d& world)> value;
    /// Index-space box (continuous, relative to nothing: absolute index coordinates) where the
    /// field is defined; it is zero outside.
    openvdb::BBoxd indexDomain;
};

/// The Marschner-Lobb field of samples::makeMarschnerLobb(n): defined on index [0, n-1]^3.
AnalyticField marschnerLobbField(int n);

/// Largest change of any channel of the Marschner-Lobb reference when its quadrature step is
/// halved from kAnalyticStep (checked by tests/bench_test.cpp): the reference's tolerance.
constexpr double kAnalyticStep = 1.0 / 16.0;  ///< index voxels
constexpr double kAnalyticTolerance = 1e-3;

/// Renders the field as seen by `plan` (its camera rays, transfer function and tauMax; the
/// plan's filter and step are not used). `step` is the quadrature step in index voxels.
/// Multithreaded over rows (oneTBB).
io::Image renderAnalytic(const render::FramePlan& plan,
                         const openvdb::math::Transform& transform,
                         const AnalyticField& field,
                         double step);

}  // namespace vdbmarch::tools
