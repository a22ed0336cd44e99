#include "brick/order.h"

#include <algorithm>
#include <cmath>

namespace vdbmarch::brick {

namespace {
Layers groupByLayer(const std::vector<int>& layerOf) {
    Layers layers;
    if (layerOf.empty())
        return layers;
    const int maxLayer = *std::max_element(layerOf.begin(), layerOf.end());
    layers.resize(static_cast<std::size_t>(maxLayer) + 1);
    for (std::size_t i = 0; i < layerOf.size(); ++i) {
        layers[static_cast<std::size_t>(layerOf[i])].push_back(static_cast<std::uint32_t>(i));
    }
    // Drop layers that hold no brick: they would be empty launches.
    layers.erase(std::remove_if(layers.begin(), layers.end(),
                                [](const std::vector<std::uint32_t>& l) { return l.empty(); }),
                 layers.end());
    return layers;
}
}  // namespace

Layers layersFromEye(const BrickSet& set, const openvdb::Vec3d& eyeIndex) {
    if (set.keys.empty())
        return {};
    openvdb::Coord e;
    for (int a = 0; a < 3; ++a) {
        // The brick whose half-open core [b B, (b + 1) B) holds the eye, exactly: the quotient's
        // rounding is corrected, since an eye on a face must belong to the brick above it.
        const double x = eyeIndex[a] - set.layout.origin[a], B = set.layout.size;
        double b = std::floor(x / B);
        if (b * B > x)
            b -= 1.0;
        else if ((b + 1.0) * B <= x)
            b += 1.0;
        const double lo = set.keyBounds.min()[a], hi = set.keyBounds.max()[a];
        e[a] = static_cast<int>(std::clamp(b, lo, hi));
    }
    std::vector<int> layerOf(set.keys.size());
    for (std::size_t i = 0; i < set.keys.size(); ++i) {
        const openvdb::Coord d = set.keys[i] - e;
        layerOf[i] = std::abs(d.x()) + std::abs(d.y()) + std::abs(d.z());
    }
    return groupByLayer(layerOf);
}

Layers layersAlongDirection(const BrickSet& set, const openvdb::Vec3d& dirIndex) {
    if (set.keys.empty())
        return {};
    std::vector<int> layerOf(set.keys.size(), 0);
    for (std::size_t i = 0; i < set.keys.size(); ++i) {
        int sum = 0;
        for (int a = 0; a < 3; ++a) {
            if (dirIndex[a] > 0) {
                sum += set.keys[i][a] - set.keyBounds.min()[a];
            } else if (dirIndex[a] < 0) {
                sum += set.keyBounds.max()[a] - set.keys[i][a];
            }
        }
        layerOf[i] = sum;
    }
    return groupByLayer(layerOf);
}

}  // namespace vdbmarch::brick
