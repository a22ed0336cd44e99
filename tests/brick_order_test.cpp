// Front-to-back layers as the kernels see them. For random brick sets, transforms and cameras,
// every ray's samples are replayed with the device's own float code (mc_frame_ray,
// mc_sample_position, mc_in_box of device/frame_shared.h, the ownership test of the kernels),
// and along every ray the layers of the owning bricks must strictly increase: no ray takes
// samples of two bricks of one layer, so one launch never composites a pixel twice and layers
// in increasing order composite front to back. Each owned sample's pixel must also lie in the
// screen rectangle that the renderer gives its brick (the tiles launched for it). Eyes are placed
// on, and one float below and above, brick faces and sample planes.
#include "brick/order.h"
#include "render/camera.h"
#include "render/frame.h"
#include "render/schedule.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <cmath>
#include <iostream>
#include <optional>
#include <random>
#include <sstream>

using openvdb::Coord;
using openvdb::Vec3d;
using vdbmarch::brick::BrickLayout;
using vdbmarch::brick::BrickSet;
using vdbmarch::brick::Layers;
namespace render = vdbmarch::render;

namespace {

constexpr int kWidth = 24, kHeight = 16;

struct Scene {
    BrickSet set;
    openvdb::math::Transform::Ptr xform;
    Coord origin;  ///< the frame origin O
};

// Keys in [-4, 5]^3, a random lattice origin, a sampled region a few voxels inside the keys'
// box (so that owned boxes are clipped cores), and a decimal voxel size.
Scene randomScene(std::mt19937& rng, int B) {
    Scene s;
    std::uniform_int_distribution<int> shift(-20, 20), inset(0, 5), pick(0, 4);
    s.set.layout = BrickLayout{B, 1, 2, Coord(shift(rng), shift(rng), shift(rng))};
    std::bernoulli_distribution keep(0.35);
    for (int z = -4; z <= 5; ++z)
        for (int y = -4; y <= 5; ++y)
            for (int x = -4; x <= 5; ++x)
                if (keep(rng))
                    s.set.keys.emplace_back(x, y, z);
    std::sort(s.set.keys.begin(), s.set.keys.end());
    for (const auto& c : s.set.keys)
        s.set.keyBounds.expand(c);
    Coord lo = s.set.layout.coreOrigin(s.set.keyBounds.min());
    Coord hi = s.set.layout.coreBox(s.set.keyBounds.max()).max();
    for (int a = 0; a < 3; ++a) {
        lo[a] += inset(rng);
        hi[a] -= inset(rng);
    }
    s.set.sampledCells = openvdb::CoordBBox(lo, hi);
    const double sizes[] = {0.3, 0.1, 0.7, 1.0, 0.45};
    openvdb::math::Mat4d m = openvdb::math::Mat4d::identity();
    m.preScale(pick(rng) == 0 ? Vec3d(0.3, 0.5, 0.2) : Vec3d(sizes[pick(rng)]));
    m.postTranslate(Vec3d(0.1 * shift(rng), -0.3 * shift(rng), 0.7));
    s.xform = openvdb::math::Transform::createLinearTransform(m);
    s.origin = render::frameOrigin(s.set.sampledCells);
    return s;
}

// Where an eye coordinate goes, relative to a brick face or a sample plane.
enum class EyeOn { Anywhere, Face, FloatBelowFace, FloatAboveFace, Plane, DoubleBelowFace };
const char* name(EyeOn e) {
    const char* names[] = {"anywhere",         "face",  "float below face",
                           "float above face", "plane", "double below face (float on it)"};
    return names[static_cast<int>(e)];
}

struct Replay {
    std::string failure;        ///< the first violation, empty when there is none
    std::size_t owned = 0;      ///< samples owned by some brick
    std::size_t crossings = 0;  ///< changes of the owning brick along rays
};

// Brick indices by key over the keys' bounding box, -1 where there is none.
struct KeyIndex {
    openvdb::CoordBBox bounds;
    std::vector<int> index;
    explicit KeyIndex(const BrickSet& set) : bounds(set.keyBounds) {
        index.assign(bounds.volume(), -1);
        for (std::size_t i = 0; i < set.keys.size(); ++i)
            index[offset(set.keys[i])] = static_cast<int>(i);
    }
    std::size_t offset(const Coord& c) const {
        const Coord d = c - bounds.min(), n = bounds.dim();
        return (static_cast<std::size_t>(d.z()) * n.y() + d.y()) * n.x() + d.x();
    }
    int at(const Coord& c) const { return bounds.isInside(c) ? index[offset(c)] : -1; }
};

// The brick whose owned box (McBrick::ownMin/ownMax, floats relative to O) holds p by the
// kernels' own test, -1 for none. Near a face, the bricks beyond it are tested too, and two
// owners are a failure.
int owner(const Scene& s, const KeyIndex& keys, const float* p, std::string& failure) {
    const BrickSet& set = s.set;
    const double B = set.layout.size;
    Coord c, from, to;
    for (int a = 0; a < 3; ++a) {
        const double x = static_cast<double>(p[a]) + s.origin[a] - set.layout.origin[a];
        c[a] = static_cast<int>(std::floor(x / B));
        const double in = x - c[a] * B;
        from[a] = c[a] - (in < 1e-3 ? 1 : 0);
        to[a] = c[a] + (in > B - 1e-3 ? 1 : 0);
    }
    int found = -1;
    for (int z = from.z(); z <= to.z(); ++z)
        for (int y = from.y(); y <= to.y(); ++y)
            for (int x = from.x(); x <= to.x(); ++x) {
                const int b = keys.at(Coord(x, y, z));
                if (b < 0)
                    continue;
                const openvdb::CoordBBox own = set.ownedCells(set.keys[b]);
                if (own.empty())
                    continue;
                float lo[3], hi[3];
                for (int a = 0; a < 3; ++a) {
                    lo[a] = static_cast<float>(own.min()[a] - s.origin[a]);
                    hi[a] = static_cast<float>(own.max()[a] + 1 - s.origin[a]);
                }
                if (mc_in_box(p, lo, hi)) {
                    if (found >= 0 && failure.empty())
                        failure = "two bricks own one sample";
                    found = b;
                }
            }
    return found;
}

// Replays the frame's samples against `layers` (brick indices into s.set.keys).
Replay replay(const Scene& s, const render::Camera& camera, double step, const Layers& layers) {
    Replay out;
    const BrickSet& set = s.set;
    const render::FrameGeometry g = render::makeFrameGeometry(camera, *s.xform, s.origin, step);
    const McFrame f = render::toDeviceFrame(g, 8, 0.0f);
    const KeyIndex keys(set);
    std::vector<int> layerOf(set.keys.size(), -1);
    for (std::size_t l = 0; l < layers.size(); ++l)
        for (auto b : layers[l])
            layerOf[b] = static_cast<int>(l);
    std::vector<render::PixelRect> rects;
    for (const Coord& key : set.keys) {
        const openvdb::CoordBBox own = set.ownedCells(key);
        rects.push_back(render::brickPixels(camera, *s.xform, g, own));
    }
    const openvdb::CoordBBox& cells = set.sampledCells;
    for (int py = 0; py < kHeight; ++py) {
        for (int px = 0; px < kWidth; ++px) {
            float o[3], d[3], p[3];
            mc_frame_ray(&f, px, py, o, d);
            const int axis = g.axisAt(px, py);
            if (!(std::fabs(d[axis]) >= 1e-12f))
                continue;  // the kernels take no sample of such a ray
            const float invDa = 1.0f / d[axis];
            const int dir = invDa > 0.0f ? 1 : -1;
            const double sLo = cells.min()[axis] - s.origin[axis] - 1.0,
                         sHi = cells.max()[axis] + 2.0 - s.origin[axis];
            const int kLo = static_cast<int>(std::floor((sLo - f.c0) / f.dz)) - 1;
            const int kHi = static_cast<int>(std::ceil((sHi - f.c0) / f.dz)) + 1;
            int last = -1, lastLayer = -1;
            for (int k = dir > 0 ? kLo : kHi; dir > 0 ? k <= kHi : k >= kLo; k += dir) {
                const float t = mc_sample_position(&f, o, d, invDa, axis, k, p);
                if (!((t >= f.tnear) & (t <= f.tfar)))
                    continue;
                const int b = owner(s, keys, p, out.failure);
                if (b < 0)
                    continue;
                ++out.owned;
                std::ostringstream where;
                where << "pixel (" << px << ", " << py << ") plane " << k << " at (" << p[0] << ", "
                      << p[1] << ", " << p[2] << ") in brick " << set.keys[b];
                const render::PixelRect& r = rects[b];
                if (out.failure.empty() && !(px >= r.x0 && px < r.x1 && py >= r.y0 && py < r.y1))
                    out.failure = "outside its brick's rectangle: " + where.str();
                if (out.failure.empty() && layerOf[b] < 0)
                    out.failure = "owned by a brick in no layer: " + where.str();
                if (b != last) {
                    if (last >= 0)
                        ++out.crossings;
                    if (out.failure.empty() && layerOf[b] <= lastLayer) {
                        out.failure = "layer " + std::to_string(layerOf[b]) + " after layer " +
                                      std::to_string(lastLayer) + ": " + where.str();
                    }
                    last = b;
                    lastLayer = layerOf[b];
                }
            }
        }
    }
    return out;
}

// The index-space position (absolute) of an eye coordinate placed as `on` says, near the face
// `face` (absolute) of the lattice; `plane` is a sample plane's coordinate relative to O.
double placeEye(EyeOn on, double face, double plane, double anywhere, int origin) {
    const float rel = static_cast<float>(face - origin);
    switch (on) {
        case EyeOn::Anywhere:
            return anywhere;
        case EyeOn::Face:
            return origin + static_cast<double>(rel);
        case EyeOn::FloatBelowFace:
            return origin + static_cast<double>(std::nextafter(rel, -INFINITY));
        case EyeOn::FloatAboveFace:
            return origin + static_cast<double>(std::nextafter(rel, INFINITY));
        case EyeOn::Plane:
            return origin + static_cast<double>(static_cast<float>(plane));
        case EyeOn::DoubleBelowFace:
            return face - 1e-12;
    }
    return anywhere;
}

struct Trial {
    Scene scene;
    render::Camera camera;
    double step = 1.0;
    std::string what;
};

// A random frame of trial number `trial`; `eyeOn`, where given, places every eye coordinate.
Trial randomTrial(std::mt19937& rng,
                  int trial,
                  bool orthographic,
                  std::optional<EyeOn> eyeOn = std::nullopt) {
    std::uniform_real_distribution<double> u(-1.0, 1.0), unit(0.0, 1.0);
    const int B = 8 * (1 + trial % 5);
    Trial t;
    t.scene = randomScene(rng, B);
    const Scene& s = t.scene;
    const double steps[] = {1.0, 0.5, 0.75, 1.5, 0.3};
    t.step = eyeOn ? 1.0 : steps[trial % 5];
    // A face of a brick inside the key bounds (eye inside the grid) or of a lattice brick beyond
    // them (outside), and a plane near it.
    const openvdb::CoordBBox kb = s.set.keyBounds;
    const int reach = trial % 2 == 0 || eyeOn ? 0 : 6;
    std::uniform_int_distribution<int> off(-reach, reach);
    Vec3d eye;
    std::ostringstream what;
    what << (orthographic ? "ortho" : "persp") << " B=" << B << " step " << t.step;
    for (int a = 0; a < 3; ++a) {
        std::uniform_int_distribution<int> key(kb.min()[a], kb.max()[a]);
        int k = key(rng) + off(rng);
        // Not the face through O: float positions near 0 are finer than the double eye.
        if (s.set.layout.origin[a] + static_cast<std::int64_t>(k) * B == s.origin[a])
            ++k;
        const double face = s.set.layout.origin[a] + static_cast<double>(k) * B;
        const double plane = std::round((face - s.origin[a]) / t.step) * t.step;
        const auto on =
            eyeOn ? *eyeOn : static_cast<EyeOn>(std::uniform_int_distribution<int>(0, 5)(rng));
        const double anywhere = face + unit(rng) * B;
        eye[a] = placeEye(on, face, plane, anywhere, s.origin[a]);
        what << " "
             << "xyz"[a] << ": " << name(on);
    }
    render::CameraSettings cs;
    cs.orthographic = orthographic;
    cs.width = kWidth;
    cs.height = kHeight;
    const Vec3d worldEye = s.xform->indexToWorld(eye);
    // Look at a point of the lattice; every few trials straight along an axis.
    Vec3d target = s.xform->indexToWorld(s.set.layout.coreOrigin(kb.min()).asVec3d() +
                                         Vec3d(unit(rng), unit(rng), unit(rng)) *
                                             ((kb.max() - kb.min()).asVec3d() + Vec3d(1)) * B);
    if (trial % 7 == 3) {
        target = worldEye;
        target[trial % 3] += (trial % 2 ? 1.0 : -1.0) * 40.0;
    }
    if ((target - worldEye).length() < 1e-6)
        target += Vec3d(1.0, 2.0, 3.0);
    cs.translate = worldEye;
    cs.lookat = target;
    Vec3d up(u(rng), u(rng), u(rng));
    if (trial % 7 == 3)
        up = Vec3d(0.0);
    up[(trial + 1) % 3] += 2.0;
    cs.up = up;
    cs.fovDegrees = 30.0 + 60.0 * unit(rng);
    cs.frame = 20.0 + 40.0 * unit(rng);
    cs.nearDepth = trial % 3 == 0 || eyeOn ? 0.0 : (trial % 3 == 1 ? 1e-3 : 0.5);
    what << " near " << cs.nearDepth;
    const openvdb::BBoxd bounds(s.xform->indexToWorld(s.set.sampledCells.min().asVec3d()),
                                s.xform->indexToWorld(s.set.sampledCells.max().asVec3d()));
    t.camera = render::resolveCamera(cs, bounds);
    // The eye is where it was placed: the kernels' float eye (perspective) is the intended one.
    if (!orthographic) {
        const render::FrameGeometry g =
            render::makeFrameGeometry(t.camera, *s.xform, s.origin, t.step);
        for (int a = 0; a < 3; ++a) {
            EXPECT_EQ(static_cast<float>(g.o0[a]), static_cast<float>(eye[a] - s.origin[a]))
                << what.str() << " axis " << a;
        }
    }
    t.what = what.str();
    return t;
}

// The frame's visible bricks and their layers as the renderer selects them
// (render::selectBricks), as brick indices into the whole set.
Layers frameLayers(const Trial& t) {
    const Scene& s = t.scene;
    const render::FrameGeometry g = render::makeFrameGeometry(t.camera, *s.xform, s.origin, t.step);
    const render::BrickSelection sel = render::selectBricks(s.set, *s.xform, t.camera, g);
    Layers layers = sel.layers;
    for (auto& l : layers)
        for (auto& b : l)
            b = sel.visible[b];
    return layers;
}

void checkRandomFramesFromSeed(unsigned seed,
                               bool orthographic,
                               int trials,
                               std::optional<EyeOn> eyeOn) {
    std::mt19937 rng(seed);
    std::size_t owned = 0, crossings = 0;
    for (int trial = 0; trial < trials; ++trial) {
        const Trial t = randomTrial(rng, trial, orthographic, eyeOn);
        const Replay r = replay(t.scene, t.camera, t.step, frameLayers(t));
        owned += r.owned;
        crossings += r.crossings;
        EXPECT_EQ(r.failure, "") << "seed " << seed << " trial " << trial << " (" << t.what << ")";
    }
    // The frames must test something: samples owned, rays crossing bricks.
    EXPECT_GT(owned, 100000u);
    EXPECT_GT(crossings, 10000u);
}

void checkRandomFrames(bool orthographic, int trials, std::optional<EyeOn> eyeOn = std::nullopt) {
    for (const unsigned seed : vdbmarch::test::seeds({1}))
        checkRandomFramesFromSeed(seed, orthographic, trials, eyeOn);
}

TEST(FrontToBack, PerspectiveLayersIncreaseAlongEveryRayOfFloatSamples) {
    checkRandomFrames(false, 120);
}

// The case of the bug report: every eye coordinate a rounding error below a brick face in
// double, on it in float, with --near 0, step 1 (the eye on a sample plane) and the eye inside
// the grid. Layers from the double eye fail here in most frames.
TEST(FrontToBack, EyeARoundingErrorBelowABrickFace) {
    checkRandomFrames(false, 40, EyeOn::DoubleBelowFace);
}

TEST(FrontToBack, OrthographicLayersIncreaseAlongEveryRayOfFloatSamples) {
    checkRandomFrames(true, 40);
}

TEST(FrontToBack, AWrongOrderIsCaught) {
    // The replay must fail on a wrong order: the layers of a good order reversed, and all
    // bricks in one layer.
    std::mt19937 rng(3);
    const Trial t = randomTrial(rng, 1, false);
    const Layers good = frameLayers(t);
    ASSERT_GT(good.size(), 2u);
    EXPECT_EQ(replay(t.scene, t.camera, t.step, good).failure, "");
    const Layers reversed(good.rbegin(), good.rend());
    EXPECT_NE(replay(t.scene, t.camera, t.step, reversed).failure.find("after layer"),
              std::string::npos);
    Layers one(1);
    for (const auto& l : good)
        one[0].insert(one[0].end(), l.begin(), l.end());
    EXPECT_NE(replay(t.scene, t.camera, t.step, one).failure.find("after layer"),
              std::string::npos);
}

}  // namespace
