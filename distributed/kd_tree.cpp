#include "distributed/kd_tree.h"

#include "device/frame_shared.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace vdbmarch::distributed {

namespace {
using openvdb::Coord;
using openvdb::Vec3d;

// The brick whose half-open core holds x along axis a, exactly (as brick::layersFromEye).
int brickOf(double x, int origin, int size) {
    const double u = x - origin, B = size;
    double b = std::floor(u / B);
    if (b * B > u)
        b -= 1.0;
    else if ((b + 1.0) * B <= u)
        b += 1.0;
    return static_cast<int>(std::clamp(b, -2.0e9, 2.0e9));
}
}  // namespace

KdTree::KdTree(const brick::BrickSet& set, int ranks)
    : mRanks(std::max(1, ranks)),
      mLo(static_cast<std::size_t>(mRanks)),
      mHi(static_cast<std::size_t>(mRanks)),
      mCount(static_cast<std::size_t>(mRanks), 0) {
    // The root is unbounded, so that every key of the lattice has an owner.
    const int big = std::numeric_limits<int>::max() / 2;
    build(set.keys, Coord(-big), Coord(big), 0, mRanks);
}

int KdTree::build(std::vector<Coord> keys, Coord lo, Coord hi, int rank0, int ranks) {
    const int index = static_cast<int>(mNodes.size());
    mNodes.emplace_back();
    if (ranks == 1) {
        mNodes[index].rank = rank0;
        mLo[rank0] = lo;
        mHi[rank0] = hi;
        mCount[rank0] = keys.size();
        return index;
    }
    const int lowerRanks = ranks / 2;
    // The lower ranks' share of the bricks, rounded to the nearest brick.
    const std::size_t target =
        (keys.size() * static_cast<std::size_t>(lowerRanks) + static_cast<std::size_t>(ranks) / 2) /
        static_cast<std::size_t>(ranks);
    // The cut of least imbalance over the three axes; of equal ones, on the longest extent (for
    // compact domains). Without keys, a cut at the box's low face leaves the lower side empty.
    int bestAxis = 0, bestCut = lo.x();
    std::size_t bestError = std::numeric_limits<std::size_t>::max();
    int bestExtent = -1;
    for (int a = 0; a < 3 && !keys.empty(); ++a) {
        std::vector<int> v(keys.size());
        for (std::size_t i = 0; i < keys.size(); ++i)
            v[i] = keys[i][a];
        std::sort(v.begin(), v.end());
        const int extent = v.back() - v.front() + 1;
        // Candidate cuts: each distinct key value (below it go the keys smaller), and past the
        // last one.
        for (std::size_t i = 0; i <= v.size(); ++i) {
            if (i > 0 && i < v.size() && v[i] == v[i - 1])
                continue;
            const int cut = i < v.size() ? v[i] : v.back() + 1;
            const std::size_t error = i > target ? i - target : target - i;
            if (error < bestError || (error == bestError && extent > bestExtent)) {
                bestError = error;
                bestAxis = a;
                bestCut = cut;
                bestExtent = extent;
            }
        }
    }
    std::vector<Coord> lower, upper;
    for (const Coord& k : keys)
        (k[bestAxis] < bestCut ? lower : upper).push_back(k);
    keys.clear();
    Coord lowerHi = hi, upperLo = lo;
    lowerHi[bestAxis] = bestCut;
    upperLo[bestAxis] = bestCut;
    mNodes[index].axis = bestAxis;
    mNodes[index].cut = bestCut;
    const int l = build(std::move(lower), lo, lowerHi, rank0, lowerRanks);
    const int u = build(std::move(upper), upperLo, hi, rank0 + lowerRanks, ranks - lowerRanks);
    mNodes[index].lower = l;
    mNodes[index].upper = u;
    return index;
}

bool KdTree::contains(int r, const Coord& key) const {
    const Coord& lo = domainLo(r);
    const Coord& hi = domainHi(r);
    for (int a = 0; a < 3; ++a) {
        if (key[a] < lo[a] || key[a] >= hi[a])
            return false;
    }
    return true;
}

Vec3d floatEye(const render::FrameGeometry& g) {
    const McFrame f = render::toDeviceFrame(g, MC_AXIS_BLOCK, 0.0f);
    float o[3], d[3];
    mc_frame_ray(&f, 0, 0, o, d);  // every ray of a perspective frame starts here
    return g.origin.asVec3d() + Vec3d(o[0], o[1], o[2]);
}

Vec3d floatDirection(const render::FrameGeometry& g) {
    const McFrame f = render::toDeviceFrame(g, MC_AXIS_BLOCK, 0.0f);
    float o[3], d[3];
    mc_frame_ray(&f, 0, 0, o, d);  // every ray of an orthographic frame has this direction
    return Vec3d(d[0], d[1], d[2]);
}

std::vector<int> KdTree::visibilityOrder(const render::FrameGeometry& g,
                                         const brick::BrickLayout& layout) const {
    Coord eye(0);
    Vec3d dir(0.0);
    if (g.orthographic) {
        dir = floatDirection(g);
    } else {
        const Vec3d e = floatEye(g);
        for (int a = 0; a < 3; ++a)
            eye[a] = brickOf(e[a], layout.origin[a], layout.size);
    }
    std::vector<int> order;
    std::vector<int> stack{0};
    while (!stack.empty()) {
        const Node& n = mNodes[static_cast<std::size_t>(stack.back())];
        stack.pop_back();
        if (n.axis < 0) {
            order.push_back(n.rank);
            continue;
        }
        // Perspective: the eye's side first (its brick below the cut: the lower side). Along an
        // axis the rays do not move (d = 0) neither side is in front of the other.
        const bool lowerFirst = g.orthographic ? !(dir[n.axis] < 0.0) : eye[n.axis] < n.cut;
        stack.push_back(lowerFirst ? n.upper : n.lower);
        stack.push_back(lowerFirst ? n.lower : n.upper);
    }
    return order;
}

void keepDomain(
    brick::BrickSet& set, const KdTree& tree, int rank, const std::vector<int>& order, int shell) {
    std::vector<int> position(static_cast<std::size_t>(tree.ranks()), 0);
    for (std::size_t i = 0; i < order.size(); ++i)
        position[static_cast<std::size_t>(order[i])] = static_cast<int>(i);
    const Coord& lo = tree.domainLo(rank);
    const Coord& hi = tree.domainHi(rank);
    auto owner = [&](const Coord& key) {
        for (int r = 0; r < tree.ranks(); ++r) {
            if (tree.contains(r, key))
                return r;
        }
        return rank;
    };
    std::vector<Coord> kept;
    openvdb::CoordBBox bounds;
    for (const Coord& key : set.keys) {
        bool keep = tree.contains(rank, key);
        if (!keep && shell > 0) {
            // Chebyshev distance from the domain's box of keys.
            int distance = 0;
            for (int a = 0; a < 3; ++a) {
                const int d = key[a] < lo[a]    ? lo[a] - key[a]
                              : key[a] >= hi[a] ? key[a] - hi[a] + 1
                                                : 0;
                distance = std::max(distance, d);
            }
            keep = distance <= shell && position[static_cast<std::size_t>(owner(key))] <
                                            position[static_cast<std::size_t>(rank)];
        }
        if (keep) {
            kept.push_back(key);
            bounds.expand(key);
        }
    }
    set.keys = std::move(kept);  // still sorted: a subsequence of sorted keys
    set.keyBounds = bounds;
}

}  // namespace vdbmarch::distributed
