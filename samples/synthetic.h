// Synthetic VDB grids with known answers, for tests, benchmarks and the built-in scene.
#pragma once

#include <openvdb/openvdb.h>

#include <cstdint>
#include <vector>

namespace vdbmarch::samples {

/// Marschner-Lobb test function on [-1,1]^3 (Marschner & Lobb 1994), values in [0,1]:
/// rho = (1 - sin(pi z / 2) + alpha (1 + cos(2 pi fM cos(pi r / 2)))) / (2 (1 + alpha)),
/// r = sqrt(x^2 + y^2), with fM = 6 and alpha = 0.25.
double marschnerLobb(double x, double y, double z);

/// Dense grid of n^3 voxels sampling marschnerLobb: voxel i in [0, n) sits at world
/// x = -1 + 2 i / (n - 1) (same for y, z), so the transform maps index to [-1,1]^3.
openvdb::FloatGrid::Ptr makeMarschnerLobb(int n);

/// Density profile of the fog sphere: rho(r) = peak * (1 - (r/R)^2) inside r < R, else 0.
double fogSphereDensity(double r, double radius, double peak);

/// Fog sphere of radius `radiusVoxels` centred at index (0,0,0) (voxel size 1, identity
/// transform), density from fogSphereDensity with the given peak.
openvdb::FloatGrid::Ptr makeFogSphere(double radiusVoxels, double peak = 1.0);

/// Narrow-band level set (class GRID_LEVEL_SET) of a sphere of radius `radius` world units
/// centred at `centre`, voxels of `voxelSize`, band half width 3 voxels
/// (openvdb::tools::createLevelSetSphere).
openvdb::FloatGrid::Ptr makeLevelSetSphere(double radius,
                                           const openvdb::Vec3d& centre = openvdb::Vec3d(0.0),
                                           double voxelSize = 1.0);

/// Smooth noise cloud: a band-limited value noise inside a soft ellipsoid, n^3 index extent,
/// values in [0,1], deterministic for a seed.
openvdb::FloatGrid::Ptr makeNoiseCloud(int n, std::uint32_t seed = 1);

/// Sparse scene: `count` small blobs spread over an index extent of `extent`^3, plus a few
/// active tiles of constant density, so both leaves and tiles are active.
openvdb::FloatGrid::Ptr makeSparseScene(int extent, int count, std::uint32_t seed = 1);

/// One blob of the sparse scene: a fog sphere (fogSphereDensity) around an integer centre.
struct SparseBlob {
    openvdb::Coord centre;
    double radius = 0.0;  ///< in voxels, 3..8
    double peak = 0.0;    ///< density at the centre, 0.5..1
};

/// One constant active tile of the sparse scene.
struct SparseTile {
    int level = 1;            ///< tree level as Tree::addTile takes it: 1 = 8^3, 2 = 128^3
    openvdb::CoordBBox bbox;  ///< the voxels it covers
    float value = 0.05f;
};

/// What makeSparseScene builds, for tests: blobs lie inside [0, extent)^3, do not touch each
/// other or a tile; two 8^3 tiles, plus a 128^3 tile when extent >= 256.
/// Throws InputError when extent < 32, count < 0 or the blobs do not fit.
struct SparseSceneLayout {
    std::vector<SparseBlob> blobs;
    std::vector<SparseTile> tiles;
};
SparseSceneLayout sparseSceneLayout(int extent, int count, std::uint32_t seed = 1);

}  // namespace vdbmarch::samples
