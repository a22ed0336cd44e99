#include "tests/support/grids.h"

#include <openvdb/tools/Count.h>

namespace vdbmarch::test {

template <>
openvdb::FloatGrid::Ptr makeGrid<openvdb::FloatGrid>(const float& background) {
    return openvdb::FloatGrid::create(background);
}

openvdb::math::MinMax<float> minMax(const openvdb::FloatTree& tree) {
    return openvdb::tools::minMax(tree);
}

}  // namespace vdbmarch::test
