// Sort-last decomposition of a frame's bricks over processes: a k-d tree over the brick
// lattice whose cuts lie on brick boundaries, balanced by the bricks of the topology, and the
// order in which a camera sees its domains. Host only, no MPI (tests/distributed_test.cpp).
#pragma once

#include "brick/brick.h"
#include "render/frame.h"

#include <openvdb/openvdb.h>

#include <cstdint>
#include <vector>

namespace vdbmarch::distributed {

/// A k-d tree over brick keys with one leaf (a domain, a box of keys) per rank.
class KdTree {
  public:
    /// Splits the keys of `set` over `ranks` domains: each node gives its ranks' halves (the
    /// lower half of the ranks to the lower side) a share of the node's bricks proportional to
    /// their counts, cutting its longest key extent on a brick boundary. Domains may be empty
    /// (more ranks than bricks). The same set and rank count give the same tree on every process.
    KdTree(const brick::BrickSet& set, int ranks);

    int ranks() const { return mRanks; }
    /// The keys of rank `r`'s domain: half-open along each axis, [lo, hi).
    const openvdb::Coord& domainLo(int r) const { return mLo[static_cast<std::size_t>(r)]; }
    const openvdb::Coord& domainHi(int r) const { return mHi[static_cast<std::size_t>(r)]; }
    bool contains(int r, const openvdb::Coord& key) const;
    /// Bricks of `set` (the set the tree was made from) in rank `r`'s domain.
    std::uint64_t bricks(int r) const { return mCount[static_cast<std::size_t>(r)]; }

    /// The ranks front to back for the frame: at each cut the side of the kernels' float eye
    /// (perspective: the brick holding it, a face belonging to the brick above as in
    /// mc_in_box) or, orthographic, the side the rays come from. Along every ray the domains it
    /// samples then come in this order: a ray crosses each cut plane at most once, from the
    /// eye's side (docs/ARCHITECTURE.md, "Sort-last rendering").
    std::vector<int> visibilityOrder(const render::FrameGeometry& geometry,
                                     const brick::BrickLayout& layout) const;

  private:
    struct Node {
        int axis = -1;  ///< -1: a leaf
        int cut = 0;    ///< keys with key[axis] < cut go to `lower`
        int lower = -1, upper = -1;
        int rank = -1;  ///< a leaf's rank
    };
    int build(std::vector<openvdb::Coord> keys,
              openvdb::Coord lo,
              openvdb::Coord hi,
              int rank0,
              int ranks);

    int mRanks = 1;
    std::vector<Node> mNodes;
    std::vector<openvdb::Coord> mLo, mHi;
    std::vector<std::uint64_t> mCount;
};

/// The eye of the kernels' float rays in absolute index space (perspective) or their direction
/// (orthographic), as render::frameLayers takes them.
openvdb::Vec3d floatEye(const render::FrameGeometry& geometry);
openvdb::Vec3d floatDirection(const render::FrameGeometry& geometry);

/// Keeps in `set` the bricks of rank `rank`'s domain and, with `shell` > 0, the bricks within
/// `shell` keys of the domain (Chebyshev distance) whose owners come before `rank` in `order`.
/// An iso ray entering a domain needs the sample before its first (the crossing may lie
/// between them): that sample lies in a brick in front, owned by a rank composited before it.
void keepDomain(
    brick::BrickSet& set, const KdTree& tree, int rank, const std::vector<int>& order, int shell);

}  // namespace vdbmarch::distributed
