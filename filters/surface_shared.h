/* The maths of the surface and projection modes (device/frame_shared.h, MC_MODE_*): which side
 * of an isosurface a value lies on, where between two samples the surface crosses, how a hit is
 * shaded, and the colour of a maximum intensity projection.
 *
 * Shared between the OpenCL program and the C++ reference; see trilinear_shared.h. */

/* Whether value v lies inside the surface of `iso`: fog volumes (insideSign +1) are inside
 * where the value is at least the isovalue, level sets (-1) where it is at most. NaN is
 * outside. */
MC_FN mc_i32 mc_iso_inside(mc_real v, mc_real iso, mc_real insideSign) {
    return insideSign * (v - iso) >= MC_REAL(0.0);
}

/* Where between a sample outside (value vPrev) and the next one inside (v) the surface lies, as
 * a fraction of the way: the zero of the linear interpolation of the two values, in [0, 1]. */
MC_FN mc_real mc_iso_weight(mc_real vPrev, mc_real v, mc_real iso) {
    const mc_real dv = v - vPrev;
    mc_real w = dv != MC_REAL(0.0) ? (iso - vPrev) / dv : MC_REAL(1.0);
    if (!(w >= MC_REAL(0.0)))
        w = w < MC_REAL(0.0) ? MC_REAL(0.0) : MC_REAL(1.0); /* negative, or NaN */
    return w < MC_REAL(1.0) ? w : MC_REAL(1.0);
}

/* Shades a surface hit: g the index-space gradient there, p its position (index space relative
 * to the frame origin), view the unit world direction towards the eye, base the surface's
 * colour. Writes rgb. The unit outward normal n is the world-space gradient (gradToWorld),
 * pointing away from the inside (-insideSign), or 0 where |g| <= minGradient.
 *   MC_SHADER_PHONG     Blinn-Phong of filters/shading_shared.h (mc_shade, two-sided)
 *   MC_SHADER_DIFFUSE   base * |n . view|: one light at the eye, two-sided
 *   MC_SHADER_MATTE     base, unlit
 *   MC_SHADER_NORMAL    base * (n + 1) / 2
 *   MC_SHADER_POSITION  base * ((world position - box min) / box extent), positionColour */
MC_FN void mc_surface_shade(const MC_CONST McShading* s,
                            const mc_real* g,
                            mc_real insideSign,
                            const mc_real* p,
                            const mc_real* view,
                            const mc_real* base,
                            mc_real* rgb) {
    for (mc_i32 c = 0; c < 3; ++c)
        rgb[c] = base[c];
    if (s->shader == MC_SHADER_PHONG) {
        mc_shade(s, g, view, MC_REAL(1.0), rgb);
        return;
    }
    if (s->shader == MC_SHADER_MATTE)
        return;
    if (s->shader == MC_SHADER_POSITION) {
        for (mc_i32 r = 0; r < 3; ++r) {
            const MC_CONST float* m = &s->positionColour[4 * r];
            rgb[r] *=
                (mc_real)m[0] * p[0] + (mc_real)m[1] * p[1] + (mc_real)m[2] * p[2] + (mc_real)m[3];
        }
        return;
    }
    mc_real n[3] = {MC_REAL(0.0), MC_REAL(0.0), MC_REAL(0.0)};
    const mc_real gi = mc_sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    if (gi > (mc_real)s->minGradient) {
        for (mc_i32 r = 0; r < 3; ++r) {
            n[r] = -insideSign * ((mc_real)s->gradToWorld[4 * r] * g[0] +
                                  (mc_real)s->gradToWorld[4 * r + 1] * g[1] +
                                  (mc_real)s->gradToWorld[4 * r + 2] * g[2]);
        }
        const mc_real inv = MC_REAL(1.0) / mc_sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (mc_i32 r = 0; r < 3; ++r)
            n[r] *= inv;
    }
    if (s->shader == MC_SHADER_NORMAL) {
        for (mc_i32 c = 0; c < 3; ++c)
            rgb[c] *= MC_REAL(0.5) * (n[c] + MC_REAL(1.0));
        return;
    }
    /* MC_SHADER_DIFFUSE; without a normal the surface faces the eye. */
    const mc_real ndv = gi > (mc_real)s->minGradient
                            ? mc_fabs(n[0] * view[0] + n[1] * view[1] + n[2] * view[2])
                            : MC_REAL(1.0);
    for (mc_i32 c = 0; c < 3; ++c)
        rgb[c] *= ndv;
}

/* The colour of a maximum intensity projection whose largest value is v: the transfer
 * function's colour, with opacity alpha = sigma(v) * alphaScale clamped to [0, 1] (alphaScale
 * is one over the table's peak sigma, so the most opaque value of the transfer function is
 * opaque); writes premultiplied rgba. */
MC_FN void mc_mip_colour(const MC_GLOBAL float* table,
                         mc_real lo,
                         mc_real scale,
                         mc_i32 size,
                         mc_real alphaScale,
                         mc_real v,
                         mc_real* rgba) {
    mc_tf_lookup(table, lo, scale, size, v, rgba);
    mc_real a = rgba[3] * alphaScale;
    a = a > MC_REAL(0.0) ? a : MC_REAL(0.0);
    a = a < MC_REAL(1.0) ? a : MC_REAL(1.0);
    for (mc_i32 c = 0; c < 3; ++c)
        rgba[c] *= a;
    rgba[3] = a;
}
