/* Shading of a classified sample (emission colour rgb) from its gradient: Blinn-Phong with one
 * directional light, two-sided (volumes have no inside or outside),
 *   rgb' = rgb * (ka * ao + kd * ao * |n . l|) + ks * |n . h|^shininess * light,
 * with n the unit world-space normal (the index-space gradient mapped by the inverse transpose
 * of the index-to-world matrix), l the unit direction towards the light, h = normalise(l + v)
 * and v towards the eye. Where the gradient is too small to define a normal
 * (|g| <= minGradient) the sample is lit as if the normal faced the light (rgb * (ka + kd) * ao),
 * so flat regions are neither dark nor noisy. Without gradient the caller skips shading and
 * only ao scales the emission.
 *
 * The parameters are McShading (filters/shading_params_shared.h). Shared between the OpenCL
 * program and the C++ reference; see trilinear_shared.h. */

/* view: unit world-space direction towards the eye. */
MC_FN void mc_shade(
    const MC_CONST McShading* s, const mc_real* g, const mc_real* view, mc_real ao, mc_real* rgb) {
    /* Lengths are taken of the gradient divided by its largest component, so that squares
     * neither overflow for huge values (up to the voxel limit of filters/voxel_policy.h) nor
     * underflow for tiny ones; only the direction of nw is used. */
    const mc_real gm = mc_fmax(mc_fabs(g[0]), mc_fmax(mc_fabs(g[1]), mc_fabs(g[2])));
    const mc_real gs = gm > MC_REAL(0.0) ? MC_REAL(1.0) / gm : MC_REAL(0.0);
    const mc_real u[3] = {g[0] * gs, g[1] * gs, g[2] * gs};
    mc_real nw[3];
    MC_UNROLL
    for (mc_i32 r = 0; r < 3; ++r) {
        nw[r] = (mc_real)s->gradToWorld[4 * r] * u[0] + (mc_real)s->gradToWorld[4 * r + 1] * u[1] +
                (mc_real)s->gradToWorld[4 * r + 2] * u[2];
    }
    const mc_real gi = gm * mc_sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    const mc_real ka = (mc_real)s->ka, kd = (mc_real)s->kd;
    if (!(gi > (mc_real)s->minGradient)) {
        MC_UNROLL
        for (mc_i32 c = 0; c < 3; ++c)
            rgb[c] = rgb[c] * (ka + kd) * ao;
        return;
    }
    const mc_real inv = MC_REAL(1.0) / mc_sqrt(nw[0] * nw[0] + nw[1] * nw[1] + nw[2] * nw[2]);
    const mc_real l[3] = {(mc_real)s->light[0], (mc_real)s->light[1], (mc_real)s->light[2]};
    mc_real h[3] = {l[0] + view[0], l[1] + view[1], l[2] + view[2]};
    const mc_real hl = mc_sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    const mc_real hinv = hl > MC_REAL(0.0) ? MC_REAL(1.0) / hl : MC_REAL(0.0);
    const mc_real ndl = mc_fabs((nw[0] * l[0] + nw[1] * l[1] + nw[2] * l[2]) * inv);
    const mc_real ndh = mc_fabs((nw[0] * h[0] + nw[1] * h[1] + nw[2] * h[2]) * inv * hinv);
    const mc_real spec = (mc_real)s->ks * mc_pow(ndh, (mc_real)s->shininess) * (mc_real)s->light[3];
    MC_UNROLL
    for (mc_i32 c = 0; c < 3; ++c)
        rgb[c] = rgb[c] * (ka + kd * ndl) * ao + spec;
}
