#include "brick/brick.h"

#include "base/errors.h"
#include "filters/voxel_policy.h"

#include <openvdb/tools/Dense.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

namespace vdbmarch::brick {

void validateLayout(const BrickLayout& layout) {
    if (layout.size < 8 || layout.size % 8 != 0 || layout.size > 512) {
        MC_THROW(InputError, "--brick ", layout.size,
                 " is not allowed (use a multiple of 8 from 8 to 512)");
    }
    if (layout.lo < 0 || layout.hi < 0 || layout.lo > layout.size || layout.hi > layout.size) {
        MC_THROW(InputError, "halo ", layout.lo, "/", layout.hi, " does not fit brick size ",
                 layout.size);
    }
}

namespace {
int floorDiv(int a, int b) {
    const int q = a / b;
    return (a % b != 0 && ((a < 0) != (b < 0))) ? q - 1 : q;
}

// Keys of the bricks whose dense block overlaps the index box `box`.
openvdb::CoordBBox keysTouching(const openvdb::CoordBBox& box, const BrickLayout& layout) {
    openvdb::Coord lo, hi;
    for (int a = 0; a < 3; ++a) {
        // Block of key K spans [K*B - lo, K*B + B - 1 + hi].
        lo[a] = floorDiv(box.min()[a] - layout.hi - layout.origin[a], layout.size);
        hi[a] = floorDiv(box.max()[a] + layout.lo - layout.origin[a], layout.size);
    }
    return openvdb::CoordBBox(lo, hi);
}
}  // namespace

openvdb::Coord keyOfCell(const BrickLayout& layout, const openvdb::Coord& c) {
    return openvdb::Coord(floorDiv(c.x() - layout.origin.x(), layout.size),
                          floorDiv(c.y() - layout.origin.y(), layout.size),
                          floorDiv(c.z() - layout.origin.z(), layout.size));
}

BrickLayout anchoredLayout(const openvdb::FloatGrid& grid, int size, int lo, int hi) {
    BrickLayout layout{size, lo, hi};
    const openvdb::CoordBBox region = sampledRegion(grid, lo, hi);
    if (!region.empty()) {
        for (int a = 0; a < 3; ++a)
            layout.origin[a] = floorDiv(region.min()[a], 8) * 8;
    }
    return layout;
}

openvdb::CoordBBox sampledRegion(const openvdb::FloatGrid& grid, int lo, int hi) {
    const openvdb::CoordBBox active = grid.evalActiveVoxelBoundingBox();
    if (active.empty())
        return openvdb::CoordBBox();
    return openvdb::CoordBBox(active.min() - openvdb::Coord(hi), active.max() + openvdb::Coord(lo));
}

BrickSet coverActiveTopology(const openvdb::FloatGrid& grid, const BrickLayout& layout) {
    validateLayout(layout);
    BrickSet set;
    set.layout = layout;
    set.sampledCells = sampledRegion(grid, layout.lo, layout.hi);
    std::vector<openvdb::Coord>& keys = set.keys;
    auto addBox = [&](const openvdb::CoordBBox& box) {
        const openvdb::CoordBBox k = keysTouching(box, layout);
        for (int z = k.min().z(); z <= k.max().z(); ++z) {
            for (int y = k.min().y(); y <= k.max().y(); ++y) {
                for (int x = k.min().x(); x <= k.max().x(); ++x) {
                    keys.emplace_back(x, y, z);
                }
            }
        }
    };
    const openvdb::FloatTree& tree = grid.tree();
    for (auto leaf = tree.cbeginLeaf(); leaf; ++leaf) {
        addBox(leaf->getNodeBoundingBox());
    }
    // Active tiles: the iterator stops above the leaves, so it does not visit every voxel.
    auto tiles = tree.cbeginValueOn();
    tiles.setMaxDepth(openvdb::FloatTree::ValueOnCIter::LEAF_DEPTH - 1);
    for (; tiles; ++tiles) {
        openvdb::CoordBBox box;
        tiles.getBoundingBox(box);
        addBox(box);
    }
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    // A block can touch a leaf while its core lies outside the sampled region (the leaf's
    // active voxels are further away than the support): such a brick would own no sample.
    keys.erase(std::remove_if(keys.begin(), keys.end(),
                              [&](const openvdb::Coord& k) { return set.ownedCells(k).empty(); }),
               keys.end());
    for (const openvdb::Coord& k : keys)
        set.keyBounds.expand(k);
    return set;
}

namespace {
// The ranges of the 8^3 cells of a block's core over their taps (CellRanges): cell c along an
// axis reads block voxels [8c, 8c + 8 + lo + hi). Separable, a plane of the
// block at a time (min and max over x windows of each row, then over y windows), folded into
// the cells whose z window holds the plane, so the scratch is one plane's worth.
CellRanges computeCellRanges(const float* block, const BrickLayout& layout) {
    const int n = layout.size / kRangeCell, dim = layout.dim();
    const int w = kRangeCell + layout.lo + layout.hi;
    const std::size_t cells = static_cast<std::size_t>(n) * n * n;
    CellRanges r;
    r.min.assign(cells, std::numeric_limits<float>::max());
    r.max.assign(cells, std::numeric_limits<float>::lowest());
    std::vector<float> rowMin(static_cast<std::size_t>(dim) * n), rowMax(rowMin.size());
    for (int z = 0; z < dim; ++z) {
        const float* plane = block + static_cast<std::size_t>(z) * dim * dim;
        for (int y = 0; y < dim; ++y) {
            const float* row = plane + static_cast<std::size_t>(y) * dim;
            for (int cx = 0; cx < n; ++cx) {
                const auto [mn, mx] =
                    std::minmax_element(row + kRangeCell * cx, row + kRangeCell * cx + w);
                rowMin[static_cast<std::size_t>(y) * n + cx] = *mn;
                rowMax[static_cast<std::size_t>(y) * n + cx] = *mx;
            }
        }
        // The cells whose window [8 cz, 8 cz + w) holds z.
        const int czLo = z >= w ? (z - w) / kRangeCell + 1 : 0;
        const int czHi = std::min(n - 1, z / kRangeCell);
        for (int cy = 0; cy < n; ++cy) {
            for (int cx = 0; cx < n; ++cx) {
                float mn = std::numeric_limits<float>::max();
                float mx = std::numeric_limits<float>::lowest();
                for (int y = kRangeCell * cy; y < kRangeCell * cy + w; ++y) {
                    mn = std::min(mn, rowMin[static_cast<std::size_t>(y) * n + cx]);
                    mx = std::max(mx, rowMax[static_cast<std::size_t>(y) * n + cx]);
                }
                for (int cz = czLo; cz <= czHi; ++cz) {
                    const std::size_t i = (static_cast<std::size_t>(cz) * n + cy) * n + cx;
                    r.min[i] = std::min(r.min[i], mn);
                    r.max[i] = std::max(r.max[i], mx);
                }
            }
        }
    }
    return r;
}
}  // namespace

BrickRange extractBrick(const openvdb::FloatGrid& grid,
                        const BrickLayout& layout,
                        const openvdb::Coord& key,
                        float* dst) {
    const openvdb::CoordBBox box = layout.paddedBox(key);
    // OpenVDB's LayoutXYZ has x as the fastest-moving index (the brick tests compare every
    // voxel with the grid). Serial: the caller runs bricks in parallel.
    openvdb::tools::Dense<float, openvdb::tools::LayoutXYZ> dense(box, dst);
    openvdb::tools::copyToDense(grid, dense, /*serial=*/true);
    // The voxel policy (filters/voxel_policy.h) maps NaN, infinities and denormals to values
    // every filter can take; the reference renderer's sampler applies the same function.
    const float nan = filters::nanReplacement(grid.background());
    BrickRange r;
    r.min = std::numeric_limits<float>::max();
    r.max = std::numeric_limits<float>::lowest();
    const std::size_t n = layout.voxels();
    for (std::size_t i = 0; i < n; ++i) {
        float v = dst[i];
        if (filters::needsSanitizing(v)) {
            r.nonFinite |= !std::isfinite(v);
            v = filters::sanitizeVoxel(v, nan);
            dst[i] = v;
        }
        r.min = std::min(r.min, v);
        r.max = std::max(r.max, v);
    }
    r.cells = computeCellRanges(dst, layout);
    return r;
}

namespace {
// Walks the tree's nodes over a box, comparing every value it holds there with the first.
class ConstantScan {
  public:
    explicit ConstantScan(bool leaves) : mLeaves(leaves) {}
    bool have() const { return mHave; }
    float value() const { return mValue; }

    bool root(const openvdb::FloatTree::RootNodeType& root, const openvdb::CoordBBox& box) {
        using Child = openvdb::FloatTree::RootNodeType::ChildNodeType;
        return cells<Child>(box, [&](const openvdb::Coord& c, const openvdb::CoordBBox& part) {
            if (const Child* child = root.probeConstNode<Child>(c))
                return internal(*child, part);
            return same(root.getValue(c));  // a root tile, or the background
        });
    }

  private:
    // Calls fn(origin, part) for every cell of NodeT's size that meets `box`, with the part of
    // `box` in it, while fn returns true.
    template <typename NodeT, typename Fn>
    static bool cells(const openvdb::CoordBBox& box, Fn&& fn) {
        constexpr int dim = static_cast<int>(NodeT::DIM);
        const openvdb::Coord lo = box.min() & ~(dim - 1), hi = box.max() & ~(dim - 1);
        for (int z = lo.z(); z <= hi.z(); z += dim) {
            for (int y = lo.y(); y <= hi.y(); y += dim) {
                for (int x = lo.x(); x <= hi.x(); x += dim) {
                    const openvdb::Coord c(x, y, z);
                    openvdb::CoordBBox part(c, c + openvdb::Coord(dim - 1));
                    part.intersect(box);
                    if (!fn(c, part))
                        return false;
                }
            }
        }
        return true;
    }

    template <typename NodeT>
    bool internal(const NodeT& node, const openvdb::CoordBBox& box) {
        using Child = typename NodeT::ChildNodeType;
        return cells<Child>(box, [&](const openvdb::Coord& c, const openvdb::CoordBBox& part) {
            const openvdb::Index n = NodeT::coordToOffset(c);
            if (!node.isChildMaskOn(n))
                return same(node.getTable()[n].getValue());
            if constexpr (std::is_same_v<Child, openvdb::FloatTree::LeafNodeType>) {
                return mLeaves && leaf(*node.getTable()[n].getChild(), part);
            } else {
                return internal(*node.getTable()[n].getChild(), part);
            }
        });
    }

    bool leaf(const openvdb::FloatTree::LeafNodeType& leaf, const openvdb::CoordBBox& box) {
        for (int z = box.min().z(); z <= box.max().z(); ++z) {
            for (int y = box.min().y(); y <= box.max().y(); ++y) {
                for (int x = box.min().x(); x <= box.max().x(); ++x) {
                    if (!same(leaf.getValue(openvdb::Coord(x, y, z))))
                        return false;
                }
            }
        }
        return true;
    }

    // Bit patterns, not values: -0 and 0 differ in a filter's result, NaNs are all unequal.
    bool same(float v) {
        std::uint32_t bits;
        std::memcpy(&bits, &v, sizeof bits);
        if (!mHave) {
            mHave = true;
            mValue = v;
            mBits = bits;
            return true;
        }
        return bits == mBits;
    }

    bool mLeaves;
    bool mHave = false;
    float mValue = 0.0f;
    std::uint32_t mBits = 0;
};
}  // namespace

std::optional<ConstantBlock> constantBlock(const openvdb::FloatGrid& grid,
                                           const BrickLayout& layout,
                                           const openvdb::Coord& key,
                                           bool leaves) {
    ConstantScan scan(leaves);
    if (!scan.root(grid.tree().root(), layout.paddedBox(key)) || !scan.have())
        return std::nullopt;
    // The voxel policy, as extractBrick applies it to each voxel.
    ConstantBlock block;
    float v = scan.value();
    if (filters::needsSanitizing(v)) {
        block.nonFinite = !std::isfinite(v);
        v = filters::sanitizeVoxel(v, filters::nanReplacement(grid.background()));
    }
    block.value = v;
    return block;
}

std::vector<std::optional<ConstantBlock>> constantBlocks(const openvdb::FloatGrid& grid,
                                                         const BrickSet& set,
                                                         const std::vector<std::uint32_t>& indices,
                                                         bool leaves) {
    std::vector<std::optional<ConstantBlock>> out(indices.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, indices.size()),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i)
                              out[i] =
                                  constantBlock(grid, set.layout, set.keys[indices[i]], leaves);
                      });
    return out;
}

BrickRange constantRange(const ConstantBlock& block) {
    BrickRange r;
    r.min = r.max = block.value;
    r.nonFinite = block.nonFinite;
    r.constant = true;
    return r;
}

std::vector<BrickRange> extractBricks(const openvdb::FloatGrid& grid,
                                      const BrickSet& set,
                                      const std::vector<std::uint32_t>& indices,
                                      float* dst) {
    std::vector<BrickRange> ranges(indices.size());
    const std::size_t stride = set.layout.voxels();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, indices.size()),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                              ranges[i] = extractBrick(grid, set.layout, set.keys[indices[i]],
                                                       dst + i * stride);
                          }
                      });
    return ranges;
}

}  // namespace vdbmarch::brick
