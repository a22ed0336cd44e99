/* Parameters of the shading model of filters/shading_shared.h and of the surface shaders of
 * filters/surface_shared.h, shared by the host and the OpenCL program (fixed-width fields, no
 * float3). Guarded: a plain type, not filter maths. */
#ifndef MC_SHADING_PARAMS_SHARED_H
#define MC_SHADING_PARAMS_SHARED_H

#include "base/cl_compat.h"

/* Shaders of surfaces (iso mode and level sets), --shader; see filters/surface_shared.h. */
#define MC_SHADER_PHONG 0
#define MC_SHADER_DIFFUSE 1
#define MC_SHADER_MATTE 2
#define MC_SHADER_NORMAL 3
#define MC_SHADER_POSITION 4

typedef struct McShading {
    float gradToWorld[12]; /* rows of the 3x3 inverse transpose, padded to 4 */
    float light[4];        /* unit direction towards the light, world space; w: highlight */
    float ka, kd, ks, shininess;
    float minGradient; /* index-space gradient magnitude below which there is no normal */
    float aoStrength;
    float bilateralRangeK; /* 1 / (2 sigma_r^2) of the bilateral filter */
    mc_i32 shader;         /* MC_SHADER_* (surfaces only) */
    /* Affine map (rows of 3x4) from a position in index space relative to the frame origin to
     * the colour of the position shader: (world - box min) / box extent per axis. */
    float positionColour[12];
} McShading;

#endif
