// Writes the seed corpus of fuzz_vdb_file: small .vdb files covering the writer's variants
// (zip, blosc, half floats, tiles, a vector grid, several grids, no grids). Compressed: an
// uncompressed file holds its internal nodes' dense value tables (hundreds of kB).
// Usage: make_corpus OUTPUT_FOLDER
#include <openvdb/openvdb.h>

#include <iostream>
#include <string>

int main(int argc, char** argv) {
    if (argc != 2) {
        std::cerr << "usage: make_corpus OUTPUT_FOLDER\n";
        return 2;
    }
    openvdb::initialize();
    const std::string dir = argv[1];
    auto floatGrid = [](const char* name) {
        openvdb::FloatGrid::Ptr g = openvdb::FloatGrid::create(0.0f);
        g->setName(name);
        auto acc = g->getAccessor();
        acc.setValue(openvdb::Coord(0, 0, 0), 1.0f);
        acc.setValue(openvdb::Coord(3, -2, 9), 0.5f);
        return g;
    };
    auto write = [&](const std::string& name, const openvdb::GridCPtrVec& grids, uint32_t comp) {
        openvdb::io::File f(dir + "/" + name);
        f.setCompression(comp);
        f.write(grids);
    };
    write("float_zip.vdb", {floatGrid("density")}, openvdb::io::COMPRESS_ZIP);
    write("float_blosc.vdb", {floatGrid("density")},
          openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK);
    openvdb::FloatGrid::Ptr half = floatGrid("density");
    half->setSaveFloatAsHalf(true);
    write("float_half.vdb", {half}, openvdb::io::COMPRESS_ZIP);
    openvdb::FloatGrid::Ptr tiles = openvdb::FloatGrid::create(0.0f);
    tiles->setName("tiles");
    tiles->tree().fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(7)), 2.0f, true);
    write("float_tile.vdb", {tiles}, openvdb::io::COMPRESS_ZIP);
    openvdb::Vec3SGrid::Ptr vel = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    vel->setName("vel");
    vel->tree().setValue(openvdb::Coord(1), openvdb::Vec3s(1.0f));
    write("vec3s.vdb", {vel}, openvdb::io::COMPRESS_ZIP);
    write("two_grids.vdb", {vel, floatGrid("smoke")}, openvdb::io::COMPRESS_ZIP);
    write("no_grids.vdb", openvdb::GridCPtrVec{}, openvdb::io::COMPRESS_ZIP);
    return 0;
}
