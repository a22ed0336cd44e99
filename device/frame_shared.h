/* Structures shared by the host and the OpenCL program, and the per-sample maths every path
 * uses (ray setup, sample positions, ownership, compositing). C subset of base/cl_compat.h;
 * fixed-width fields, explicit padding, no float3 (16 bytes on the device). The host checks the
 * sizes with static_assert and a device layout test compares offsets.
 *
 * Spaces: all positions are in index space relative to the frame origin O (an integer voxel
 * near the grid's centre), so precision does not depend on where the volume sits. Rays are
 *   origin(x, y) = o0 + x ou + y ov,  dir(x, y) = d0 + x du + y dv
 * for the pixel-centre coordinates x = px + 0.5, y = py + 0.5. The direction is not unit
 * length: its component along the camera's forward axis is 1 in world space, so the ray
 * parameter t is the depth along the view axis and near/far clip on t directly.
 *
 * Slice-aligned sampling: sample k of a ray lies on the plane s = c0 + k dz perpendicular to
 * the ray's sampling axis a (chosen per block of MC_AXIS_BLOCK x MC_AXIS_BLOCK pixels by the
 * host), so the samples of a ray are the same whichever bricks hold them. */
#ifndef MC_FRAME_SHARED_H
#define MC_FRAME_SHARED_H

#include "base/cl_compat.h"
#include "base/expm1_shared.h"
#include "filters/shading_params_shared.h"

/* Render modes (--mode) and what the two accumulators of a pixel, acc and aux (float4 each),
 * hold in each:
 *   MC_MODE_DVR  emission-absorption: acc (r, g, b, tau) premultiplied colour and optical depth;
 *                aux (Kahan compensation of tau, depth, depth taken (0/1), unused). The depth is
 *                the t of the first sample at which tau reaches depthTau.
 *   MC_MODE_MIP  maximum intensity projection: acc the premultiplied colour of the largest value
 *                so far (mc_mip_colour); aux (unused, t of that sample, sampled (0/1), value).
 *   MC_MODE_ISO  first crossing of the isovalue: before the hit acc (gradient of the last
 *                sample taken in the bricks so far, 0) and aux (plane k of that sample, unused,
 *                sample taken (0/1), its value); after it acc (shaded colour, 1) and aux (unused, t
 * of the hit, 1, unused). Keeping the previous sample lets a crossing bracketed by samples of two
 * bricks be refined exactly as within one brick. */
#define MC_MODE_DVR 0
#define MC_MODE_MIP 1
#define MC_MODE_ISO 2

/* Pixels per side of the blocks that share a sampling axis; work-group tiles divide it. */
#define MC_AXIS_BLOCK 16

/* Slots of the device counters: a work-group adds its samples into slot group % this and its
 * global voxel reads into slot MC_COUNTER_SLOTS + group % this, so that 32-bit slots do not
 * overflow on large frames (up to about 1.7e13 reads a frame). */
#define MC_COUNTER_SLOTS 4096

typedef struct McFrame {
    float o0[4], ou[4], ov[4]; /* ray origin model (index space rel. O), w unused */
    float d0[4], du[4], dv[4]; /* ray direction model */
    mc_i32 width, height;      /* image size in pixels */
    mc_i32 tile;               /* work-group tile edge in pixels */
    mc_i32 axisBlocksX;        /* axis blocks per image row */
    float tnear, tfar;         /* clip range of t (depth along the view axis) */
    float dz;                  /* plane spacing in voxels (--step) */
    float c0;                  /* plane offset: plane k at c0 + k * dz */
    float tauMax;              /* a ray has stopped once acc[3] > tauMax: in dvr the optical
                                  depth of the cutoff, in iso 0.5 (acc[3] is 1 after the hit),
                                  in mip infinity */
    float tfLo, tfScale;       /* TF lookup: u = (v - tfLo) * tfScale in [0, 1] */
    mc_i32 tfSize;             /* entries in the TF table */
    mc_i32 pad0;
    mc_i32 brickDim; /* dense block edge B + lo + hi */
    mc_i32 mode;     /* MC_MODE_* */
    mc_i32 pad1;
    float indexToWorld[12]; /* rows of the 3x3 linear part, padded to 4 (view directions) */
    float isovalue;         /* iso: the value of the surface */
    float insideSign;       /* iso: +1 inside where value >= isovalue (fog), -1 where <= (sets) */
    float background;       /* the grid's background: every tap of a sample outside all bricks */
    float depthTau;         /* dvr: optical depth at which the depth channel is taken */
    float mipAlphaScale;    /* mip: opacity per unit of sigma (1 / the TF's peak sigma) */
    float pad2, pad3, pad4;
    McShading shading;
} McFrame;

/* One brick of the device pool. It owns the samples in [ownMin, ownMax): its core [coreMin,
 * coreMin + B) clipped to the sampled region, where a sample can have a tap on the grid's active
 * voxels (brick::sampledRegion). Samples outside that region have only background taps; no
 * brick owns them, and the C++ reference does not take them either. */
typedef struct McBrick {
    mc_i32 coreMin[4]; /* index-space core origin relative to O; w unused */
    mc_i32 ownMin[4];  /* owned box, relative to O, half-open; w unused */
    mc_i32 ownMax[4];
    mc_u32 slot; /* slot in the pool: its voxels start at slot * dim^3 */
    mc_i32 pad0, pad1, pad2;
} McBrick;

/* One work-group: a screen tile inside one brick. */
typedef struct McWork {
    mc_u32 brick;        /* index into the McBrick array of the launch */
    mc_i32 tileX, tileY; /* first pixel of the tile */
    mc_i32 march;        /* mc_work_march(sampling axis, direction of the tile's rays) */
} McWork;

/* The sampling axis (0 x, 1 y, 2 z) of a tile's axis block, and the direction its rays run
 * along it (+1 or -1; the same for every ray of a tile routed to lockstep or march). */
MC_FN mc_i32 mc_work_march(mc_i32 axis, mc_i32 step) {
    return axis | (step < 0 ? 4 : 0);
}
MC_FN mc_i32 mc_work_axis(mc_i32 march) {
    return march & 3;
}
MC_FN mc_i32 mc_work_step(mc_i32 march) {
    return (march & 4) ? -1 : 1;
}

/* The ray of pixel (px, py); returns 0 when the ray cannot be sampled along `axis`. */
MC_FN void mc_frame_ray(MC_CONST const McFrame* f, mc_i32 px, mc_i32 py, float* o, float* d) {
    const float x = (float)px + 0.5f, y = (float)py + 0.5f;
    MC_UNROLL
    for (mc_i32 a = 0; a < 3; ++a) {
        o[a] = f->o0[a] + x * f->ou[a] + y * f->ov[a];
        d[a] = f->d0[a] + x * f->du[a] + y * f->dv[a];
    }
}

/* Component `axis` of a 3-vector, as selects: an index known only at run time (the axis of a
 * program that takes it at run time) keeps the whole array in memory, on a GPU off chip, where
 * selects keep it in registers; with the axis a constant they fold to the component. */
MC_FN float mc_axis_f(const float* v, mc_i32 axis) {
    return axis == 0 ? v[0] : (axis == 1 ? v[1] : v[2]);
}
MC_FN mc_i32 mc_axis_i(const mc_i32* v, mc_i32 axis) {
    return axis == 0 ? v[0] : (axis == 1 ? v[1] : v[2]);
}

/* Position of sample k on a ray (o, d) along `axis`, and its t. The coordinate along the axis
 * is the plane itself, exactly; the other two follow the ray. Every path calls this, so a
 * sample has the same position bit for bit whichever brick or kernel evaluates it. */
MC_FN float mc_sample_position(MC_CONST const McFrame* f,
                               const float* o,
                               const float* d,
                               float invDa,
                               mc_i32 axis,
                               mc_i32 k,
                               float* p) {
    const float s = f->c0 + (float)k * f->dz;
    /* Selects, not o[axis] and a store to p[axis]: an index known only at run time keeps the
     * array in memory, which the lanes of a loop vectorised across rays would then share. */
    const float oAxis = mc_axis_f(o, axis);
    const float t = (s - oAxis) * invDa;
    MC_UNROLL
    for (mc_i32 a = 0; a < 3; ++a) {
        p[a] = a == axis ? s : o[a] + t * d[a];
    }
    return t;
}

/* Whether position p lies in the half-open box [lo, hi) a brick owns (McBrick): the exact
 * partition that gives every sample to one brick. All six tests are evaluated (no short
 * circuit), so that the code is straight-line and vectorises across rays
 * (device/kernels/raycast.cl). */
MC_FN mc_i32 mc_in_box(const float* p, const float* lo, const float* hi) {
    return (p[0] >= lo[0]) & (p[0] < hi[0]) & (p[1] >= lo[1]) & (p[1] < hi[1]) & (p[2] >= lo[2]) &
           (p[2] < hi[2]);
}

/* Emission-absorption compositing of one segment: the accumulator holds premultiplied colour
 * and the optical depth tau (not a product of (1 - alpha)), so transmittance T = exp(-tau)
 * stays accurate over very many steps. The segment's opacity is 1 - exp(-sigma len), computed
 * with expm1 so that tiny optical depths keep their precision and infinite ones give 1; expm1
 * and exp are the shared straight-line ones (base/expm1_shared.h). tau is summed with Kahan
 * compensation (`tauError` carries the lost low bits while a ray is in a brick): a million tiny
 * steps then lose no more than a few float roundings. */
MC_FN void mc_composite(float* acc, float* tauError, const float* rgbs, float len) {
    const float od = rgbs[3] * len;
    if (od > 0.0f) {
        const float T = mc_expf(-acc[3]);
        const float alpha = -mc_expm1f(-od);
        const float w = T * alpha;
        acc[0] += w * rgbs[0];
        acc[1] += w * rgbs[1];
        acc[2] += w * rgbs[2];
        const float y = od - *tauError;
        const float t = acc[3] + y;
        /* An infinite optical depth leaves nothing to compensate. */
        *tauError = (t - acc[3]) - y;
        if (!(*tauError == *tauError) || t == INFINITY)
            *tauError = 0.0f;
        acc[3] = t;
    }
}

#endif /* MC_FRAME_SHARED_H */
