/* Parameters of the shading model of filters/shading_shared.h, shared by the host and the
 * OpenCL program (fixed-width fields, no float3). Guarded: a plain type, not filter maths. */
#ifndef MC_SHADING_PARAMS_SHARED_H
#define MC_SHADING_PARAMS_SHARED_H

typedef struct McShading {
    float gradToWorld[12]; /* rows of the 3x3 inverse transpose, padded to 4 */
    float light[4];        /* unit direction towards the light, world space; w: highlight */
    float ka, kd, ks, shininess;
    float minGradient; /* index-space gradient magnitude below which there is no normal */
    float aoStrength;
    float bilateralRangeK; /* 1 / (2 sigma_r^2) of the bilateral filter */
    float pad0;
} McShading;

#endif
