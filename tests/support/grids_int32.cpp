#include "tests/support/grids.h"

namespace vdbmarch::test {

template <>
openvdb::Int32Grid::Ptr makeGrid<openvdb::Int32Grid>(const openvdb::Int32& background) {
    return openvdb::Int32Grid::create(background);
}

}  // namespace vdbmarch::test
