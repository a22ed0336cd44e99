// Grids the tests build by hand, made in grids_*.cpp. Constructing an OpenVDB grid instantiates
// every virtual member of its Grid and Tree classes (OpenVDB declares no extern templates for
// them), with the parallel tree algorithms they call: a test source that writes
// `openvdb::FloatGrid::create()` itself spends most of its compile time there, under the
// sanitizers above all (README, CI's time). Here each grid type is instantiated once, a source
// each so that they compile side by side; an ASan and UBSan build compiles them without the
// sanitizers (tests/CMakeLists.txt).
#pragma once

#include <openvdb/openvdb.h>

namespace vdbmarch::test {

/// An empty grid, as GridT::create(background) makes it: for FloatGrid, Vec3SGrid, Int32Grid,
/// DoubleGrid, BoolGrid and MaskGrid.
template <typename GridT>
typename GridT::Ptr makeGrid(const typename GridT::ValueType& background);
template <>
openvdb::FloatGrid::Ptr makeGrid<openvdb::FloatGrid>(const float& background);
template <>
openvdb::Vec3SGrid::Ptr makeGrid<openvdb::Vec3SGrid>(const openvdb::Vec3s& background);
template <>
openvdb::Int32Grid::Ptr makeGrid<openvdb::Int32Grid>(const openvdb::Int32& background);
template <>
openvdb::DoubleGrid::Ptr makeGrid<openvdb::DoubleGrid>(const double& background);
template <>
openvdb::BoolGrid::Ptr makeGrid<openvdb::BoolGrid>(const bool& background);
template <>
openvdb::MaskGrid::Ptr makeGrid<openvdb::MaskGrid>(const bool& background);

template <typename GridT>
typename GridT::Ptr makeGrid() {
    return makeGrid<GridT>(openvdb::zeroVal<typename GridT::ValueType>());
}

/// A deep copy (tree, transform and metadata), as grid.deepCopy() makes it, through the virtual
/// deepCopyGrid(): the copy is constructed where the grid's class was instantiated.
template <typename GridT>
typename GridT::Ptr copyGrid(const GridT& grid) {
    return openvdb::gridPtrCast<GridT>(grid.deepCopyGrid());
}

/// The smallest and largest value of the tree's active voxels and tiles (openvdb::tools::minMax).
openvdb::math::MinMax<float> minMax(const openvdb::FloatTree& tree);

}  // namespace vdbmarch::test
