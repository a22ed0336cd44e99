#include "tests/support/grids.h"

namespace vdbmarch::test {

template <>
openvdb::DoubleGrid::Ptr makeGrid<openvdb::DoubleGrid>(const double& background) {
    return openvdb::DoubleGrid::create(background);
}

}  // namespace vdbmarch::test
