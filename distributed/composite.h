// The per-pixel compositing of sort-last rendering: two partial results of one pixel, the
// front one (rendered from the bricks nearer the eye along the pixel's ray) and the back one,
// combined into the partial result of both, as one process would have accumulated them. Host
// only, no MPI (tests/distributed_test.cpp). A pixel is the kernels' two accumulators
// (device/frame_shared.h): acc then aux, 8 floats.
#pragma once

#include "render/modes.h"

#include <cstddef>

namespace vdbmarch::distributed {

/// Floats of one pixel's partial result: acc (4) then aux (4).
inline constexpr int kPixelFloats = 8;

/// What compositing needs of a frame.
struct CompositeRule {
    render::RenderMode mode = render::RenderMode::Dvr;
    /// dvr: the optical depth past which a ray takes no more samples (McFrame::tauMax).
    float tauMax = 0.0f;
};

/// back = front over back, for `pixels` pixels of 8 floats each:
/// - dvr: C = C_front + exp(-tau_front) C_back, tau = tau_front + tau_back, in double then
///   rounded. The back ray started at transmittance 1 where one process continues the front's,
///   so the sum differs from one process's by float rounding (the back's samples were weighted
///   by exp(-tau_back) where one process weights them by exp(-tau_front - tau_back)). A front ray
///   past tauMax has stopped: the back adds nothing. A ray that one process stops inside the
///   back's part is continued there to its own cutoff: up to exp(-tauMax) (--cutoff) of
///   transmittance more (none with --cutoff 0). The depth is the front's where it was taken,
///   else the back's, which the back took at its own optical depth (later than one process,
///   which counts the front's too).
/// - mip: the back's maximum where it is larger (or the front has none): the same comparison
///   the kernel makes sample by sample, so bit for bit.
/// - iso: the front's hit where it has one, else the back's: bit for bit, given that the back
///   rendered the bricks in front of it that hold the sample before its first (keepDomain).
void compositeOver(const CompositeRule& rule, const float* front, float* back, std::size_t pixels);

}  // namespace vdbmarch::distributed
