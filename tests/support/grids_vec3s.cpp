#include "tests/support/grids.h"

namespace vdbmarch::test {

template <>
openvdb::Vec3SGrid::Ptr makeGrid<openvdb::Vec3SGrid>(const openvdb::Vec3s& background) {
    return openvdb::Vec3SGrid::create(background);
}

}  // namespace vdbmarch::test
