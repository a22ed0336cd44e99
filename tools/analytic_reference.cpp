#include "tools/analytic_reference.h"

#include "base/errors.h"
#include "samples/synthetic.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace vdbmarch::tools {

using openvdb::Vec3d;

AnalyticField marschnerLobbField(int n) {
    AnalyticField f;
    f.value = [](const Vec3d& w) { return samples::marschnerLobb(w.x(), w.y(), w.z()); };
    f.indexDomain = openvdb::BBoxd(Vec3d(0.0), Vec3d(n - 1.0));
    return f;
}

io::Image renderAnalytic(const render::FramePlan& plan,
                         const openvdb::math::Transform& transform,
                         const AnalyticField& field,
                         double step) {
    if (!(step > 0.0) || !std::isfinite(step))
        MC_THROW(InputError, "analytic reference step ", step, " must be positive");
    const render::FrameGeometry& g = plan.geometry;
    const render::TransferFunction& tf = plan.tf;
    io::Image image;
    image.width = g.width;
    image.height = g.height;
    image.rgba.assign(static_cast<std::size_t>(g.width) * g.height * 4, 0.0f);
    // Ray positions are index space relative to the frame origin O.
    const Vec3d O = g.origin.asVec3d();
    const Vec3d boxLo = field.indexDomain.min() - O, boxHi = field.indexDomain.max() - O;

    tbb::parallel_for(
        tbb::blocked_range<int>(0, g.height), [&](const tbb::blocked_range<int>& rows) {
            for (int py = rows.begin(); py != rows.end(); ++py) {
                for (int px = 0; px < g.width; ++px) {
                    Vec3d o, d;
                    g.ray(px, py, o, d);
                    double t0 = g.tnear, t1 = g.tfar;
                    bool miss = false;
                    for (int a = 0; a < 3; ++a) {
                        if (d[a] != 0.0) {
                            const double ta = (boxLo[a] - o[a]) / d[a],
                                         tb = (boxHi[a] - o[a]) / d[a];
                            t0 = std::max(t0, std::min(ta, tb));
                            t1 = std::min(t1, std::max(ta, tb));
                        } else if (o[a] < boxLo[a] || o[a] > boxHi[a]) {
                            miss = true;
                        }
                    }
                    if (miss || !(t0 < t1))
                        continue;
                    const double speed = d.length();  // index length per unit of t
                    const double length = (t1 - t0) * speed;
                    const long segments = std::max(1L, static_cast<long>(std::ceil(length / step)));
                    const double h = length / segments;  // equal segments covering the whole ray
                    double C[3] = {0.0, 0.0, 0.0}, tau = 0.0;
                    for (long k = 0; k < segments && tau <= plan.tauMax; ++k) {
                        const double t = t0 + (k + 0.5) * h / speed;
                        const Vec3d world = transform.indexToWorld(o + d * t + O);
                        double rgbs[4];
                        tf.lookup(field.value(world), rgbs);
                        const double od = rgbs[3] * h;
                        if (od > 0.0) {
                            const double w = std::exp(-tau) * -std::expm1(-od);
                            C[0] += w * rgbs[0];
                            C[1] += w * rgbs[1];
                            C[2] += w * rgbs[2];
                            tau += od;
                        }
                    }
                    float* out = image.pixel(px, py);
                    out[0] = static_cast<float>(C[0]);
                    out[1] = static_cast<float>(C[1]);
                    out[2] = static_cast<float>(C[2]);
                    out[3] = static_cast<float>(-std::expm1(-tau));
                }
            }
        });
    return image;
}

}  // namespace vdbmarch::tools
