#include "tests/support/grids.h"

namespace vdbmarch::test {

template <>
openvdb::BoolGrid::Ptr makeGrid<openvdb::BoolGrid>(const bool& background) {
    return openvdb::BoolGrid::create(background);
}

}  // namespace vdbmarch::test
