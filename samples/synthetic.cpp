#include "samples/synthetic.h"

#include "base/errors.h"
#include "io/vdb_reader.h"

#include <openvdb/tools/LevelSetSphere.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

namespace vdbmarch::samples {

namespace {

using openvdb::Coord;
using openvdb::CoordBBox;
using Leaf = openvdb::FloatTree::LeafNodeType;

constexpr double kPi = 3.14159265358979323846;
constexpr double kMlFrequency = 6.0;  // fM
constexpr double kMlAlpha = 0.25;

/// The parts of the Marschner-Lobb function: sin(pi z / 2) and cos(2 pi fM cos(pi r / 2)).
double mlSinTerm(double z) {
    return std::sin(kPi * z / 2.0);
}
double mlRadialTerm(double x, double y) {
    const double r = std::sqrt(x * x + y * y);
    return std::cos(2.0 * kPi * kMlFrequency * std::cos(kPi * r / 2.0));
}
double mlCombine(double sinTerm, double radialTerm) {
    return (1.0 - sinTerm + kMlAlpha * (1.0 + radialTerm)) / (2.0 * (1.0 + kMlAlpha));
}

openvdb::FloatGrid::Ptr newDensityGrid() {
    io::initialize();
    openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("density");
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    return grid;
}

int alignDown(int v, int step) {
    return v - (((v % step) + step) % step);
}

/// Fills `grid` by evaluating `voxel(ijk, value) -> active` at every voxel of `bbox`. Leaves
/// are built in parallel and handed to the tree afterwards; leaves without an active voxel are
/// dropped, so inactive voxels stay background.
template <typename VoxelFn>
void fillLeaves(openvdb::FloatGrid& grid, const CoordBBox& bbox, const VoxelFn& voxel) {
    if (bbox.empty())
        return;
    constexpr int kDim = static_cast<int>(Leaf::DIM);
    std::vector<Coord> origins;
    for (int x = alignDown(bbox.min().x(), kDim); x <= bbox.max().x(); x += kDim) {
        for (int y = alignDown(bbox.min().y(), kDim); y <= bbox.max().y(); y += kDim) {
            for (int z = alignDown(bbox.min().z(), kDim); z <= bbox.max().z(); z += kDim) {
                origins.emplace_back(x, y, z);
            }
        }
    }
    std::vector<std::unique_ptr<Leaf>> leaves(origins.size());
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, origins.size()),
        [&](const tbb::blocked_range<std::size_t>& range) {
            for (std::size_t i = range.begin(); i != range.end(); ++i) {
                CoordBBox box = CoordBBox::createCube(origins[i], kDim);
                box.intersect(bbox);
                auto leaf = std::make_unique<Leaf>(origins[i], 0.0f, false);
                bool any = false;
                Coord ijk;
                for (ijk.x() = box.min().x(); ijk.x() <= box.max().x(); ++ijk.x()) {
                    for (ijk.y() = box.min().y(); ijk.y() <= box.max().y(); ++ijk.y()) {
                        for (ijk.z() = box.min().z(); ijk.z() <= box.max().z(); ++ijk.z()) {
                            float v = 0.0f;
                            if (voxel(ijk, v)) {
                                leaf->setValueOn(Leaf::coordToOffset(ijk), v);
                                any = true;
                            }
                        }
                    }
                }
                if (any)
                    leaves[i] = std::move(leaf);
            }
        });
    openvdb::FloatTree& tree = grid.tree();
    for (auto& leaf : leaves) {
        if (leaf)
            tree.addLeaf(leaf.release());
    }
}

// Value noise: a hashed value in [0,1) at every lattice point, interpolated trilinearly with
// smoothstep weights (C1-continuous), summed over a few octaves.
std::uint32_t mix(std::uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return x;
}

class LatticeNoise {
  public:
    LatticeNoise(int extent, int period, std::uint32_t seed) : period_(period) {
        cells_ = extent / period + 2;
        values_.resize(static_cast<std::size_t>(cells_) * cells_ * cells_);
        for (int z = 0; z < cells_; ++z) {
            for (int y = 0; y < cells_; ++y) {
                for (int x = 0; x < cells_; ++x) {
                    const std::uint32_t h =
                        mix(seed ^ mix(static_cast<std::uint32_t>(x) +
                                       mix(static_cast<std::uint32_t>(y) +
                                           mix(static_cast<std::uint32_t>(z) +
                                               mix(static_cast<std::uint32_t>(period))))));
                    values_[index(x, y, z)] = static_cast<float>(h >> 8) * (1.0f / 16777216.0f);
                }
            }
        }
    }

    /// Noise at a voxel position in [0, extent)^3; in [0,1).
    double at(double x, double y, double z) const {
        const double fx = x / period_, fy = y / period_, fz = z / period_;
        const int ix = static_cast<int>(fx), iy = static_cast<int>(fy), iz = static_cast<int>(fz);
        const double tx = fade(fx - ix), ty = fade(fy - iy), tz = fade(fz - iz);
        auto v = [&](int dx, int dy, int dz) {
            return static_cast<double>(values_[index(ix + dx, iy + dy, iz + dz)]);
        };
        auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
        const double x00 = lerp(v(0, 0, 0), v(1, 0, 0), tx);
        const double x10 = lerp(v(0, 1, 0), v(1, 1, 0), tx);
        const double x01 = lerp(v(0, 0, 1), v(1, 0, 1), tx);
        const double x11 = lerp(v(0, 1, 1), v(1, 1, 1), tx);
        return lerp(lerp(x00, x10, ty), lerp(x01, x11, ty), tz);
    }

  private:
    static double fade(double t) { return t * t * (3.0 - 2.0 * t); }
    std::size_t index(int x, int y, int z) const {
        return (static_cast<std::size_t>(z) * cells_ + y) * cells_ + x;
    }

    int period_;
    int cells_ = 0;
    std::vector<float> values_;
};

double smoothstep(double e0, double e1, double x) {
    const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

/// Uniform in [0,1) from one draw; the same on every standard library, unlike
/// std::uniform_real_distribution.
double unit(std::mt19937& gen) {
    return static_cast<double>(gen()) / 4294967296.0;
}

}  // namespace

double marschnerLobb(double x, double y, double z) {
    return mlCombine(mlSinTerm(z), mlRadialTerm(x, y));
}

openvdb::FloatGrid::Ptr makeMarschnerLobb(int n) {
    if (n < 2)
        MC_THROW(InputError, "Marschner-Lobb grid needs n >= 2 voxels per side, got ", n);
    openvdb::FloatGrid::Ptr grid = newDensityGrid();
    const double h = 2.0 / (n - 1);
    openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(h);
    xform->postTranslate(openvdb::Vec3d(-1.0, -1.0, -1.0));
    grid->setTransform(xform);

    // The function separates into a z part and an (x, y) part; tabulate both with the world
    // positions the transform gives, then every voxel is two lookups.
    std::vector<double> sinTerm(n), radial(static_cast<std::size_t>(n) * n);
    auto world = [&](int i) { return xform->indexToWorld(Coord(i, 0, 0)).x(); };
    for (int k = 0; k < n; ++k)
        sinTerm[k] = mlSinTerm(world(k));
    tbb::parallel_for(0, n, [&](int j) {
        for (int i = 0; i < n; ++i) {
            radial[static_cast<std::size_t>(j) * n + i] = mlRadialTerm(world(i), world(j));
        }
    });
    fillLeaves(*grid, CoordBBox(Coord(0), Coord(n - 1)), [&](const Coord& ijk, float& v) {
        v = static_cast<float>(
            mlCombine(sinTerm[ijk.z()], radial[static_cast<std::size_t>(ijk.y()) * n + ijk.x()]));
        return true;
    });
    return grid;
}

double fogSphereDensity(double r, double radius, double peak) {
    if (!(radius > 0.0) || !(r < radius))
        return 0.0;
    const double q = r / radius;
    return peak * (1.0 - q * q);
}

openvdb::FloatGrid::Ptr makeLevelSetSphere(double radius,
                                           const openvdb::Vec3d& centre,
                                           double voxelSize) {
    if (!(radius > 0.0) || !(voxelSize > 0.0) || !std::isfinite(radius / voxelSize) ||
        radius / voxelSize > 4096.0) {
        MC_THROW(InputError, "level-set sphere radius must be in (0, 4096] voxels, got ",
                 radius / voxelSize);
    }
    io::initialize();
    openvdb::FloatGrid::Ptr grid = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
        static_cast<float>(radius), openvdb::Vec3f(centre), static_cast<float>(voxelSize), 3.0f);
    grid->setName("levelset_sphere");
    return grid;
}

openvdb::FloatGrid::Ptr makeFogSphere(double radiusVoxels, double peak) {
    if (!(radiusVoxels > 0.0) || !std::isfinite(radiusVoxels) || radiusVoxels > 4096.0) {
        MC_THROW(InputError, "fog sphere radius must be in (0, 4096] voxels, got ", radiusVoxels);
    }
    if (!(peak > 0.0) || !std::isfinite(peak)) {
        MC_THROW(InputError, "fog sphere peak density must be > 0, got ", peak);
    }
    openvdb::FloatGrid::Ptr grid = newDensityGrid();
    const int e = static_cast<int>(std::ceil(radiusVoxels));
    fillLeaves(*grid, CoordBBox(Coord(-e), Coord(e)), [&](const Coord& ijk, float& v) {
        const double r = std::sqrt(double(ijk.x()) * ijk.x() + double(ijk.y()) * ijk.y() +
                                   double(ijk.z()) * ijk.z());
        if (!(r < radiusVoxels))
            return false;
        v = static_cast<float>(fogSphereDensity(r, radiusVoxels, peak));
        return true;
    });
    return grid;
}

openvdb::FloatGrid::Ptr makeNoiseCloud(int n, std::uint32_t seed) {
    if (n < 4 || n > 4096)
        MC_THROW(InputError, "noise cloud size must be in [4, 4096], got ", n);
    openvdb::FloatGrid::Ptr grid = newDensityGrid();

    // Four octaves, from a quarter of the extent down, each half the period and amplitude.
    struct Octave {
        LatticeNoise noise;
        double amplitude;
    };
    std::vector<Octave> octaves;
    double total = 0.0;
    int period = std::max(4, n / 4);
    double amplitude = 1.0;
    for (int o = 0; o < 4 && period >= 2; ++o) {
        octaves.push_back({LatticeNoise(n, period, seed + 0x9e3779b9U * o), amplitude});
        total += amplitude;
        period /= 2;
        amplitude *= 0.5;
    }
    const double c = 0.5 * (n - 1);
    const openvdb::Vec3d radii(0.42 * n, 0.32 * n, 0.38 * n);

    fillLeaves(*grid, CoordBBox(Coord(0), Coord(n - 1)), [&](const Coord& ijk, float& v) {
        const double dx = (ijk.x() - c) / radii.x(), dy = (ijk.y() - c) / radii.y(),
                     dz = (ijk.z() - c) / radii.z();
        const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
        if (d >= 1.0)
            return false;
        const double falloff = 1.0 - smoothstep(0.55, 1.0, d);
        double sum = 0.0;
        for (const Octave& o : octaves)
            sum += o.amplitude * o.noise.at(ijk.x(), ijk.y(), ijk.z());
        const double density = std::clamp((sum / total - 0.42) * 4.0, 0.0, 1.0) * falloff;
        v = static_cast<float>(density);
        return v > 0.0f;
    });
    return grid;
}

SparseSceneLayout sparseSceneLayout(int extent, int count, std::uint32_t seed) {
    if (extent < 32 || extent > (1 << 20)) {
        MC_THROW(InputError, "sparse scene extent must be in [32, 2^20] voxels, got ", extent);
    }
    if (count < 0)
        MC_THROW(InputError, "sparse scene blob count must be >= 0, got ", count);

    SparseSceneLayout layout;
    auto addTile = [&](int level, const Coord& origin) {
        const int dim = level == 1 ? 8 : 128;
        layout.tiles.push_back({level, CoordBBox::createCube(origin, dim), 0.05f});
    };
    const int a = alignDown(extent - 8, 8);
    addTile(1, Coord(0, 0, 0));
    addTile(1, Coord(a, 0, a));
    if (extent >= 256)
        addTile(2, Coord(0, alignDown(extent - 128, 128), 0));

    std::mt19937 gen(seed);
    const long maxAttempts = 1000L * (count + 1);
    for (long attempt = 0; attempt < maxAttempts && static_cast<int>(layout.blobs.size()) < count;
         ++attempt) {
        SparseBlob b;
        b.radius = 3.0 + 5.0 * unit(gen);
        b.peak = 0.5 + 0.5 * unit(gen);
        const int e = static_cast<int>(std::ceil(b.radius));
        const auto span = static_cast<std::uint32_t>(extent - 2 * e);
        b.centre = Coord(e + static_cast<int>(gen() % span), e + static_cast<int>(gen() % span),
                         e + static_cast<int>(gen() % span));
        CoordBBox box(b.centre - Coord(e + 1), b.centre + Coord(e + 1));
        const bool hitsTile =
            std::any_of(layout.tiles.begin(), layout.tiles.end(),
                        [&](const SparseTile& t) { return t.bbox.hasOverlap(box); });
        const bool hitsBlob =
            std::any_of(layout.blobs.begin(), layout.blobs.end(), [&](const SparseBlob& o) {
                const openvdb::Vec3d d = (b.centre - o.centre).asVec3d();
                return d.length() <= b.radius + o.radius + 2.0;
            });
        if (!hitsTile && !hitsBlob)
            layout.blobs.push_back(b);
    }
    if (static_cast<int>(layout.blobs.size()) < count) {
        MC_THROW(InputError, "cannot place ", count, " separate blobs in an extent of ", extent,
                 " voxels");
    }
    return layout;
}

openvdb::FloatGrid::Ptr makeSparseScene(int extent, int count, std::uint32_t seed) {
    const SparseSceneLayout layout = sparseSceneLayout(extent, count, seed);
    openvdb::FloatGrid::Ptr grid = newDensityGrid();
    openvdb::FloatTree& tree = grid->tree();
    for (const SparseTile& t : layout.tiles)
        tree.addTile(t.level, t.bbox.min(), t.value, true);
    openvdb::FloatGrid::Accessor acc = grid->getAccessor();
    for (const SparseBlob& b : layout.blobs) {
        const int e = static_cast<int>(std::ceil(b.radius));
        for (int x = -e; x <= e; ++x) {
            for (int y = -e; y <= e; ++y) {
                for (int z = -e; z <= e; ++z) {
                    const double r = std::sqrt(double(x * x + y * y + z * z));
                    if (r < b.radius) {
                        acc.setValueOn(b.centre.offsetBy(x, y, z),
                                       static_cast<float>(fogSphereDensity(r, b.radius, b.peak)));
                    }
                }
            }
        }
    }
    return grid;
}

}  // namespace vdbmarch::samples
