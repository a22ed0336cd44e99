#include "tests/support/grids.h"

namespace vdbmarch::test {

template <>
openvdb::MaskGrid::Ptr makeGrid<openvdb::MaskGrid>(const bool& background) {
    return openvdb::MaskGrid::create(background);
}

}  // namespace vdbmarch::test
