/* Ray-casting kernels. Each launch renders one front-to-back layer of bricks: a work-group is
 * one screen tile inside one brick (McWork), continuing the per-pixel accumulators in the
 * frame's mode (McFrame.mode: emission-absorption, maximum intensity or first isosurface hit;
 * device/frame_shared.h). Built with the options of FilterConfig::programOptions and
 * device::Raycaster::setProgram (device/kernels/variants.txt lists them all).
 *
 * The host guarantees: no two bricks of a launch own samples of the same ray, so each pixel has
 * at most one writer per launch; and launches run in layer order, so along a ray the bricks are
 * composited front to back.
 *
 * The program's files, one job each, included below in this order: ray.cl (the ray code the
 * paths share), modes.cl (a sample in the frame's mode), direct.cl, lockstep.cl and march.cl
 * (the three paths); the occlusion between layers is here. The test probes are a program of
 * their own (probes.cl). */

#include "base/cl_compat.h"
#include "device/frame_shared.h"
#include "filters/all_filters_shared.h"

/* Asks for no contraction into fma in the kernels below, which a compiler might apply in one
 * place and not another. It follows the shared headers, which are compiled with the
 * implementation's default (the program has always been built so, and moving the pragma above
 * them changes the images). PoCL's code generator fuses regardless, so the sums that must agree
 * between differently shaped code (the separable filters and the plane sums of the march path)
 * are written as explicit fma (filters/separable_shared.h). */
#pragma OPENCL FP_CONTRACT OFF

// clang-format off
#include "device/kernels/ray.cl"
#include "device/kernels/modes.cl"
#include "device/kernels/direct.cl"
#include "device/kernels/lockstep.cl"
#include "device/kernels/march.cl"
// clang-format on

/* Occlusion between layers: one work-item per screen tile of `frame->tile` pixels writes 1
 * when every ray of the tile has stopped (its optical depth passed tauMax), so the host can
 * leave out the tiles, bricks, uploads and launches behind it. A stopped ray takes no further
 * samples, so leaving those tiles out does not change the image. */
__kernel void mc_stopped_tiles(__global const float4* restrict accum,
                               __constant McFrame* frame,
                               int tilesX,
                               int tilesY,
                               __global uchar* restrict stopped) {
    const int t = (int)get_global_id(0);
    if (t >= tilesX * tilesY || stopped[t])
        return; /* stopped after an earlier layer: it stays so, as a ray's tau only grows */
    const int tile = frame->tile;
    const int x0 = (t % tilesX) * tile, y0 = (t / tilesX) * tile;
    const int x1 = min(x0 + tile, frame->width), y1 = min(y0 + tile, frame->height);
    for (int y = y0; y < y1; ++y) {
        for (int x = x0; x < x1; ++x) {
            if (!(accum[2 * (y * frame->width + x)].w > frame->tauMax)) {
                stopped[t] = 0; /* one ray still marching is enough: most tiles end here */
                return;
            }
        }
    }
    stopped[t] = 1;
}
