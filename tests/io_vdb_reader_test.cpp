// Reading .vdb files: errors for missing, foreign, truncated files and wrong grids; the real
// data set (blosc, half floats, non-cubic voxels).
#include "base/errors.h"
#include "io/vdb_precheck.h"
#include "io/vdb_reader.h"
#include "tests/support/grids.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <openvdb/io/File.h>
#include <openvdb/io/Stream.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;
using vdbmarch::InputError;
namespace io = vdbmarch::io;

class TempFolder {
  public:
    TempFolder() {
        static std::atomic<int> counter{0};
        path_ =
            fs::temp_directory_path() / ("vdbmarch_vdb_reader_test_" + std::to_string(::getpid()) +
                                         "_" + std::to_string(counter++));
        fs::remove_all(path_);
        fs::create_directories(path_);
    }
    ~TempFolder() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    std::string file(const std::string& name) const { return (path_ / name).string(); }

  private:
    fs::path path_;
};

std::string realFile(const char* name) {
    return vdbmarch::test::realDataPath(name);
}

// The shared real data is part of the test setup: a missing file fails the test.
#define REQUIRE_REAL_FILE(path)                             \
    do {                                                    \
        if (!fs::exists(path))                              \
            FAIL() << "shared real data missing: " << path; \
    } while (0)

void writeBytes(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    ASSERT_TRUE(out.good());
}

std::string readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// The InputError message `f` throws, or "" (and a failure) when it throws nothing or else.
template <typename F>
std::string inputErrorOf(F&& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected InputError, got another exception: " << e.what();
        return "";
    }
    ADD_FAILURE() << "expected InputError, nothing was thrown";
    return "";
}

#define EXPECT_CONTAINS(haystack, needle) \
    EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "message: " << (haystack)

/// A small float grid with known contents: three voxels in three leaves and one 8^3 tile.
openvdb::FloatGrid::Ptr knownFloatGrid(const std::string& name, float scale) {
    openvdb::FloatGrid::Ptr g = vdbmarch::test::makeGrid<openvdb::FloatGrid>(0.0f);
    g->setName(name);
    g->setGridClass(openvdb::GRID_FOG_VOLUME);
    g->tree().setValue(openvdb::Coord(1, 2, 3), 0.25f * scale);
    g->tree().setValue(openvdb::Coord(40, 2, 3), 0.5f * scale);
    g->tree().setValue(openvdb::Coord(-20, 30, 3), 1.0f * scale);
    g->tree().addTile(1, openvdb::Coord(64, 64, 64), 0.125f * scale, true);
    return g;
}

/// vel (vec3s), smoke (float), density (float): name order and file order differ.
std::string writeMixedFile(const TempFolder& tmp) {
    io::initialize();
    openvdb::Vec3SGrid::Ptr vel =
        vdbmarch::test::makeGrid<openvdb::Vec3SGrid>(openvdb::Vec3s(0.0f));
    vel->setName("vel");
    vel->tree().setValue(openvdb::Coord(0, 0, 0), openvdb::Vec3s(1.0f, 2.0f, 3.0f));
    openvdb::FloatGrid::Ptr smoke = knownFloatGrid("smoke", 1.0f);
    smoke->setTransform(openvdb::math::Transform::createLinearTransform(0.5));
    openvdb::FloatGrid::Ptr density = knownFloatGrid("density", 2.0f);
    openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(1.0);
    xform->preScale(openvdb::Vec3d(1.0, 2.0, 3.0));
    density->setTransform(xform);
    const std::string path = tmp.file("mixed.vdb");
    openvdb::io::File(path).write({vel, smoke, density});
    return path;
}

TEST(VdbReader, MissingFileIsInputError) {
    TempFolder tmp;
    const std::string path = tmp.file("nope.vdb");
    const std::string msg = inputErrorOf([&] { io::listGrids(path); });
    EXPECT_EQ(msg, "cannot open '" + path + "': no such file");
    EXPECT_CONTAINS(inputErrorOf([&] { io::readFloatGrid(path, ""); }), "no such file");
}

TEST(VdbReader, FolderIsInputError) {
    TempFolder tmp;
    const std::string path = tmp.file("dir.vdb");
    fs::create_directories(path);
    EXPECT_CONTAINS(inputErrorOf([&] { io::listGrids(path); }), "is a directory");
}

TEST(VdbReader, TextFileIsNotAVdbFile) {
    TempFolder tmp;
    const std::string path = tmp.file("notes.vdb");
    writeBytes(path, "this is a text file and not a volume at all\n");
    EXPECT_EQ(inputErrorOf([&] { io::listGrids(path); }), "'" + path + "' is not a VDB file");
    EXPECT_EQ(inputErrorOf([&] { io::readFloatGrid(path, "density"); }),
              "'" + path + "' is not a VDB file");
}

TEST(VdbReader, TinyAndEmptyFilesAreNotVdbFiles) {
    TempFolder tmp;
    for (const std::string& bytes :
         {std::string(), std::string(" BD"), std::string(" BDV\0\0\0", 7)}) {
        const std::string path = tmp.file("tiny.vdb");
        writeBytes(path, bytes);
        EXPECT_CONTAINS(inputErrorOf([&] { io::listGrids(path); }), "is not a VDB file");
    }
}

TEST(VdbReader, MagicNumberIsCheckedAgainstARealFile) {
    const std::string real = realFile("smoke_blender_openusd_000003.vdb");
    REQUIRE_REAL_FILE(real);
    // The first eight bytes of every VDB file: 0x56444220 as a little-endian int64.
    const std::string head = readBytes(real).substr(0, 8);
    EXPECT_EQ(head, std::string(" BDV\0\0\0\0", 8));

    TempFolder tmp;
    std::string bytes = readBytes(real);
    bytes[4] = 1;  // a wrong high word
    const std::string path = tmp.file("badmagic.vdb");
    writeBytes(path, bytes);
    EXPECT_CONTAINS(inputErrorOf([&] { io::listGrids(path); }), "is not a VDB file");
}

TEST(VdbReader, PrecheckReportsTheDescriptorTable) {
    const std::string real = realFile("smoke_houdini_gaffer.vdb");
    REQUIRE_REAL_FILE(real);
    const io::VdbFileLayout layout = io::precheckVdbFile(real);
    EXPECT_EQ(layout.fileBytes, 2511715u);  // as the data set's README lists it
    EXPECT_EQ(layout.formatVersion, 222u);
    EXPECT_TRUE(layout.hasGridOffsets);
    ASSERT_EQ(layout.grids.size(), 1u);
    EXPECT_EQ(layout.grids[0].name, "density");
    EXPECT_EQ(layout.grids[0].treeType, "Tree_float_5_4_3");
    EXPECT_TRUE(layout.grids[0].savedAsHalf);
    EXPECT_LT(layout.grids[0].gridPos, layout.grids[0].blockPos);
    EXPECT_LE(layout.grids[0].endPos, static_cast<std::int64_t>(layout.fileBytes));
}

void expectTruncatedCopiesFail(const std::string& real) {
    const std::string bytes = readBytes(real);
    ASSERT_GT(bytes.size(), 1000u);
    TempFolder tmp;
    const std::vector<std::size_t> sizes = {8,
                                            12,
                                            20,
                                            57,
                                            100,
                                            300,
                                            1000,
                                            bytes.size() / 4,
                                            bytes.size() / 2,
                                            bytes.size() - 100,
                                            bytes.size() - 1};
    for (std::size_t n : sizes) {
        SCOPED_TRACE("truncated to " + std::to_string(n) + " bytes");
        const std::string path = tmp.file("cut_" + std::to_string(n) + ".vdb");
        writeBytes(path, bytes.substr(0, n));
        const std::string a = inputErrorOf([&] { io::listGrids(path); });
        EXPECT_CONTAINS(a, "'" + path + "' is not a readable VDB file: ");
        EXPECT_LT(a.size(), 400u);
        if (n >= bytes.size() / 4) {
            // Cut inside the grid's data: the descriptor table says where the grid ends.
            EXPECT_CONTAINS(a, "truncated (grid 'density' ends at byte ");
        }
        const std::string b = inputErrorOf([&] { io::readFloatGrid(path, ""); });
        EXPECT_CONTAINS(b, "is not a readable VDB file");
        const std::string c = inputErrorOf([&] { io::readFloatGrid(path, "density"); });
        EXPECT_CONTAINS(c, "is not a readable VDB file");
    }
}

TEST(VdbReader, TruncatedHalfFloatFileIsInputError) {
    // Not blosc-compressed: OpenVDB itself reads a truncated copy without complaint.
    const std::string real = realFile("smoke_houdini_gaffer.vdb");
    REQUIRE_REAL_FILE(real);
    expectTruncatedCopiesFail(real);
}

TEST(VdbReader, TruncatedBloscFileIsInputError) {
    const std::string real = realFile("smoke_blender_openusd_000003.vdb");
    REQUIRE_REAL_FILE(real);
    expectTruncatedCopiesFail(real);
}

TEST(VdbReader, CorruptGridCountIsInputError) {
    const std::string real = realFile("smoke_blender_openusd_000003.vdb");
    REQUIRE_REAL_FILE(real);
    std::string bytes = readBytes(real);
    // Make the first metadata entry claim a huge value size.
    TempFolder tmp;
    const std::string path = tmp.file("corrupt.vdb");
    const std::size_t metaCountAt = 8 + 4 + 4 + 4 + 1 + 36;
    bytes[metaCountAt] = '\xff';
    bytes[metaCountAt + 1] = '\xff';
    bytes[metaCountAt + 2] = '\xff';
    bytes[metaCountAt + 3] = '\x7f';
    writeBytes(path, bytes);
    EXPECT_CONTAINS(inputErrorOf([&] { io::listGrids(path); }), "is not a readable VDB file");
}

TEST(VdbReader, UnknownGridNameListsTheGrids) {
    TempFolder tmp;
    const std::string path = writeMixedFile(tmp);
    EXPECT_EQ(inputErrorOf([&] { io::readFloatGrid(path, "temperature"); }),
              "no grid named 'temperature' in '" + path +
                  "'; grids: vel (vec3s), smoke (float), density (float)");
}

TEST(VdbReader, VectorGridGivesTheTypeMessage) {
    TempFolder tmp;
    const std::string path = writeMixedFile(tmp);
    EXPECT_EQ(inputErrorOf([&] { io::readFloatGrid(path, "vel"); }),
              "grid 'vel' in '" + path + "' is a vec3s grid; vdbmarch renders scalar float grids");
}

TEST(VdbReader, FileWithoutFloatGridSaysSo) {
    TempFolder tmp;
    io::initialize();
    openvdb::Vec3SGrid::Ptr vel =
        vdbmarch::test::makeGrid<openvdb::Vec3SGrid>(openvdb::Vec3s(0.0f));
    vel->setName("vel");
    openvdb::Int32Grid::Ptr ids = vdbmarch::test::makeGrid<openvdb::Int32Grid>(0);
    ids->setName("ids");
    const std::string path = tmp.file("nofloat.vdb");
    openvdb::io::File(path).write({vel, ids});
    EXPECT_EQ(inputErrorOf([&] { io::readFloatGrid(path, ""); }),
              "'" + path + "' has no float grid; grids: vel (vec3s), ids (int32)");
}

TEST(VdbReader, EmptyNameTakesTheFirstFloatGridInFileOrder) {
    TempFolder tmp;
    const std::string path = writeMixedFile(tmp);
    openvdb::FloatGrid::Ptr g = io::readFloatGrid(path, "");
    ASSERT_TRUE(g);
    EXPECT_EQ(g->getName(), "smoke");  // not "density", which sorts first
    EXPECT_FLOAT_EQ(g->tree().getValue(openvdb::Coord(40, 2, 3)), 0.5f);
    EXPECT_DOUBLE_EQ(g->voxelSize().x(), 0.5);

    openvdb::FloatGrid::Ptr d = io::readFloatGrid(path, "density");
    EXPECT_EQ(d->getName(), "density");
    EXPECT_FLOAT_EQ(d->tree().getValue(openvdb::Coord(40, 2, 3)), 1.0f);
}

TEST(VdbReader, ListGridsFillsTheSummaryInFileOrder) {
    TempFolder tmp;
    const std::string path = writeMixedFile(tmp);
    const std::vector<io::GridSummary> grids = io::listGrids(path);
    ASSERT_EQ(grids.size(), 3u);
    EXPECT_EQ(grids[0].name, "vel");
    EXPECT_EQ(grids[0].valueType, "vec3s");
    EXPECT_EQ(grids[0].activeVoxels, 1u);

    const io::GridSummary& s = grids[1];
    EXPECT_EQ(s.name, "smoke");
    EXPECT_EQ(s.valueType, "float");
    EXPECT_EQ(s.gridClass, "fog volume");
    EXPECT_EQ(s.activeVoxels, 3u + 512u);  // three voxels and one 8^3 tile
    EXPECT_EQ(s.activeTiles, 1u);
    EXPECT_EQ(s.leafNodes, 3u);
    EXPECT_EQ(s.indexBBox,
              openvdb::CoordBBox(openvdb::Coord(-20, 2, 3), openvdb::Coord(71, 71, 71)));
    EXPECT_EQ(s.voxelSize, openvdb::Vec3d(0.5));
    EXPECT_TRUE(s.uniformVoxels);
    EXPECT_GT(s.memoryBytes, 3u * 512u * sizeof(float));

    EXPECT_EQ(grids[2].name, "density");
    EXPECT_EQ(grids[2].voxelSize, openvdb::Vec3d(1.0, 2.0, 3.0));
    EXPECT_FALSE(grids[2].uniformVoxels);
}

TEST(VdbReader, DuplicateNamesAreListedAndSelectable) {
    TempFolder tmp;
    io::initialize();
    const std::string path = tmp.file("dup.vdb");
    openvdb::io::File(path).write(
        {knownFloatGrid("density", 1.0f), knownFloatGrid("density", 4.0f)});
    const std::vector<io::GridSummary> grids = io::listGrids(path);
    ASSERT_EQ(grids.size(), 2u);
    // OpenVDB numbers duplicate names; both numbered names are accepted by readFloatGrid.
    EXPECT_EQ(grids[0].name, "density[0]");
    EXPECT_EQ(grids[1].name, "density[1]");
    EXPECT_FLOAT_EQ(
        io::readFloatGrid(path, grids[1].name)->tree().getValue(openvdb::Coord(1, 2, 3)), 1.0f);
    EXPECT_FLOAT_EQ(io::readFloatGrid(path, "")->tree().getValue(openvdb::Coord(1, 2, 3)), 0.25f);
    EXPECT_FLOAT_EQ(io::readFloatGrid(path, "density")->tree().getValue(openvdb::Coord(1, 2, 3)),
                    0.25f);
    EXPECT_FLOAT_EQ(io::readFloatGrid(path, "density[0]")->tree().getValue(openvdb::Coord(1, 2, 3)),
                    0.25f);
}

TEST(VdbReader, RealBloscCtHead) {
    const std::string path = realFile("ct_head_invesalius_cranium.vdb");
    REQUIRE_REAL_FILE(path);
    const std::vector<io::GridSummary> grids = io::listGrids(path);
    ASSERT_EQ(grids.size(), 1u);
    const io::GridSummary& s = grids[0];
    EXPECT_EQ(s.name, "density");
    EXPECT_EQ(s.valueType, "float");
    EXPECT_EQ(s.gridClass, "fog volume");
    // README: active bbox 237x244x168, 3.73 M active voxels, 0.957 mm cubic voxels.
    EXPECT_EQ(s.indexBBox.dim(), openvdb::Coord(237, 244, 168));
    EXPECT_NEAR(static_cast<double>(s.activeVoxels), 3.73e6, 0.01e6);
    EXPECT_NEAR(s.voxelSize.x(), 0.957, 0.001);
    EXPECT_TRUE(s.uniformVoxels);
    EXPECT_GT(s.leafNodes, 0u);

    openvdb::FloatGrid::Ptr g = io::readFloatGrid(path, "");
    ASSERT_TRUE(g);
    EXPECT_EQ(g->activeVoxelCount(), s.activeVoxels);
    const openvdb::math::MinMax<float> mm = vdbmarch::test::minMax(g->tree());
    EXPECT_NEAR(mm.min(), 0.150, 0.001);  // README: 0.150 .. 0.988
    EXPECT_NEAR(mm.max(), 0.988, 0.001);
}

TEST(VdbReader, RealHalfFloatHoudiniSmoke) {
    const std::string path = realFile("smoke_houdini_gaffer.vdb");
    REQUIRE_REAL_FILE(path);
    openvdb::FloatGrid::Ptr g = io::readFloatGrid(path, "density");
    ASSERT_TRUE(g);
    // README: 111x222x112, 1.05 M active voxels, values 1.0e-5 .. 5.715, 0.476 cubic.
    EXPECT_EQ(g->evalActiveVoxelBoundingBox().dim(), openvdb::Coord(111, 222, 112));
    EXPECT_NEAR(static_cast<double>(g->activeVoxelCount()), 1.05e6, 0.01e6);
    const openvdb::math::MinMax<float> mm = vdbmarch::test::minMax(g->tree());
    EXPECT_NEAR(mm.max(), 5.715, 0.005);
    EXPECT_NEAR(mm.min(), 1.0e-5, 0.1e-5);
    EXPECT_NEAR(g->voxelSize().x(), 0.476, 0.001);
    EXPECT_TRUE(g->hasUniformVoxels());
}

TEST(VdbReader, RealBlenderSmokeKeepsNonCubicVoxels) {
    const std::string path = realFile("smoke_blender_openusd_000003.vdb");
    REQUIRE_REAL_FILE(path);
    const std::vector<io::GridSummary> grids = io::listGrids(path);
    ASSERT_EQ(grids.size(), 1u);
    const io::GridSummary& s = grids[0];
    // README: 0.1326 x 0.1329 x 0.1317 (not cubic), active bbox (1,1,3)..(51,49,98).
    EXPECT_NEAR(s.voxelSize.x(), 0.1326, 5e-5);
    EXPECT_NEAR(s.voxelSize.y(), 0.1329, 5e-5);
    EXPECT_NEAR(s.voxelSize.z(), 0.1317, 5e-5);
    EXPECT_FALSE(s.uniformVoxels);
    EXPECT_EQ(s.indexBBox, openvdb::CoordBBox(openvdb::Coord(1, 1, 3), openvdb::Coord(51, 49, 98)));

    openvdb::FloatGrid::Ptr g = io::readFloatGrid(path, "");
    ASSERT_TRUE(g);
    EXPECT_EQ(g->voxelSize(), s.voxelSize);
    EXPECT_FALSE(g->hasUniformVoxels());
    const openvdb::math::MinMax<float> mm = vdbmarch::test::minMax(g->tree());
    EXPECT_NEAR(mm.max(), 1.0, 1e-4);
}

TEST(VdbReader, EveryRealFileReads) {
    for (const char* name : {"ct_head_invesalius_cranium.vdb", "mri_brain_colin27_ch2bet.vdb",
                             "mri_head_unc_brainsmall.vdb", "smoke_blender_openusd_000003.vdb",
                             "smoke_houdini_gaffer.vdb"}) {
        const std::string path = realFile(name);
        if (!fs::exists(path))
            continue;
        SCOPED_TRACE(name);
        openvdb::FloatGrid::Ptr g = io::readFloatGrid(path, "");
        ASSERT_TRUE(g);
        // Blender leaves the grid class unset ("unknown"); the other four are fog volumes.
        if (std::string(name) != "smoke_blender_openusd_000003.vdb") {
            EXPECT_EQ(g->getGridClass(), openvdb::GRID_FOG_VOLUME);
        }
        EXPECT_EQ(g->background(), 0.0f);
        EXPECT_GT(g->activeVoxelCount(), 0u);
    }
}

}  // namespace

// The pre-check walks each grid the way OpenVDB reads it. For files OpenVDB wrote, that walk
// must end exactly at the offsets OpenVDB's writer recorded in the descriptor table (the end of
// the topology at blockPos, the end of the leaf buffers at endPos), and the file must read.
struct WrittenCase {
    std::string name;
    openvdb::GridCPtrVec grids;
    std::uint32_t compression;
};

std::vector<WrittenCase> openVdbWrittenCases() {
    io::initialize();
    using openvdb::io::COMPRESS_ACTIVE_MASK;
    using openvdb::io::COMPRESS_BLOSC;
    using openvdb::io::COMPRESS_NONE;
    using openvdb::io::COMPRESS_ZIP;
    std::vector<WrittenCase> cases;
    const std::uint32_t codecs[] = {COMPRESS_NONE,
                                    COMPRESS_ZIP,
                                    COMPRESS_BLOSC,
                                    COMPRESS_ACTIVE_MASK,
                                    COMPRESS_ZIP | COMPRESS_ACTIVE_MASK,
                                    COMPRESS_BLOSC | COMPRESS_ACTIVE_MASK};
    openvdb::FloatGrid::Ptr ls = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
        6.0f, openvdb::Vec3f(1, 2, 3), 0.5f);
    ls->setName("ls");
    openvdb::FloatGrid::Ptr lsHalf = vdbmarch::test::copyGrid(*ls);
    lsHalf->setName("ls_half");
    lsHalf->setSaveFloatAsHalf(true);
    openvdb::FloatGrid::Ptr known = knownFloatGrid("known", 1.0f);
    openvdb::FloatGrid::Ptr tiles = vdbmarch::test::makeGrid<openvdb::FloatGrid>(0.0f);
    tiles->setName("tiles");
    tiles->tree().addTile(3, openvdb::Coord(0), 1.0f, true);
    tiles->tree().addTile(2, openvdb::Coord(8192, 0, 0), 0.5f, true);
    openvdb::FloatGrid::Ptr empty = vdbmarch::test::makeGrid<openvdb::FloatGrid>(2.0f);
    empty->setName("empty");
    openvdb::FloatGrid::Ptr instance = openvdb::gridPtrCast<openvdb::FloatGrid>(known->copyGrid());
    instance->setName("instance");
    openvdb::Vec3SGrid::Ptr vel =
        vdbmarch::test::makeGrid<openvdb::Vec3SGrid>(openvdb::Vec3s(0.0f));
    vel->setName("vel");
    vel->tree().setValue(openvdb::Coord(3, -4, 5), openvdb::Vec3s(1, 2, 3));
    vel->tree().setValue(openvdb::Coord(300, 4, 5), openvdb::Vec3s(4, 5, 6));
    openvdb::Vec3SGrid::Ptr velHalf = vdbmarch::test::copyGrid(*vel);
    velHalf->setName("vel_half");
    velHalf->setSaveFloatAsHalf(true);
    openvdb::DoubleGrid::Ptr dbl = vdbmarch::test::makeGrid<openvdb::DoubleGrid>(-1.0);
    dbl->setName("double");
    dbl->tree().setValue(openvdb::Coord(-7, 8, 9), 3.5);
    openvdb::Int32Grid::Ptr ints = vdbmarch::test::makeGrid<openvdb::Int32Grid>(7);
    ints->setName("ints");
    ints->tree().setValue(openvdb::Coord(1, 1, 1), 9);
    ints->tree().setValueOff(openvdb::Coord(2, 1, 1), 11);
    openvdb::BoolGrid::Ptr flags = vdbmarch::test::makeGrid<openvdb::BoolGrid>(false);
    flags->setName("flags");
    flags->tree().setValue(openvdb::Coord(5, 5, 5), true);
    openvdb::MaskGrid::Ptr mask = vdbmarch::test::makeGrid<openvdb::MaskGrid>();
    mask->setName("mask");
    mask->tree().setValueOn(openvdb::Coord(-5, 5, 5));
    openvdb::FloatGrid::Ptr frustum = knownFloatGrid("frustum", 1.0f);
    frustum->setTransform(openvdb::math::Transform::createFrustumTransform(
        openvdb::BBoxd(openvdb::Vec3d(0), openvdb::Vec3d(100)), 0.5, 10.0, 0.1));
    for (std::uint32_t c : codecs) {
        const std::string tag = "codec " + std::to_string(c) + ": ";
        cases.push_back({tag + "level set", {ls}, c});
        cases.push_back({tag + "half level set", {lsHalf}, c});
        cases.push_back({tag + "many grids",
                         {known, tiles, empty, vel, velHalf, dbl, ints, flags, mask, frustum},
                         c});
        cases.push_back({tag + "instanced", {ls, known, instance}, c});
    }
    return cases;
}

TEST(VdbReader, PrecheckWalkEndsWhereOpenVdbsWriterSaysOnValidFiles) {
    TempFolder tmp;
    int n = 0;
    for (const WrittenCase& c : openVdbWrittenCases()) {
        SCOPED_TRACE(c.name);
        const std::string path = tmp.file("case" + std::to_string(n++) + ".vdb");
        openvdb::io::File f(path);
        f.setCompression(c.compression);
        f.write(c.grids);
        const io::VdbFileLayout layout = io::precheckVdbFile(path);
        ASSERT_EQ(layout.grids.size(), c.grids.size());
        int walked = 0;
        for (const io::GridDescriptorInfo& gd : layout.grids) {
            SCOPED_TRACE(gd.name);
            if (gd.isInstance) {
                EXPECT_EQ(gd.topologyEnd, 0);
                continue;
            }
            EXPECT_EQ(gd.topologyEnd, gd.blockPos);
            ++walked;
            // Bool and mask leaves store their buffers differently; the walk leaves them out.
            if (gd.treeType == "Tree_bool_5_4_3" || gd.treeType == "Tree_mask_5_4_3")
                EXPECT_EQ(gd.buffersEnd, 0);
            else
                EXPECT_EQ(gd.buffersEnd, gd.endPos);
        }
        EXPECT_GT(walked, 0);
        EXPECT_EQ(io::listGrids(path).size(), c.grids.size());
    }
}

TEST(VdbReader, PrecheckWalkEndsWhereTheRealFilesSay) {
    for (const char* name : {"ct_head_invesalius_cranium.vdb", "mri_brain_colin27_ch2bet.vdb",
                             "mri_head_unc_brainsmall.vdb", "smoke_blender_openusd_000003.vdb",
                             "smoke_houdini_gaffer.vdb"}) {
        const std::string path = realFile(name);
        if (!fs::exists(path))
            continue;
        SCOPED_TRACE(name);
        const io::VdbFileLayout layout = io::precheckVdbFile(path);
        ASSERT_EQ(layout.grids.size(), 1u);
        EXPECT_EQ(layout.grids[0].topologyEnd, layout.grids[0].blockPos);
        EXPECT_EQ(layout.grids[0].buffersEnd, layout.grids[0].endPos);
    }
}

template <typename T>
void poke(std::string& bytes, std::int64_t at, T value) {
    std::memcpy(&bytes[static_cast<std::size_t>(at)], &value, sizeof(T));
}
template <typename T>
T peek(const std::string& bytes, std::int64_t at) {
    T v;
    std::memcpy(&v, &bytes[static_cast<std::size_t>(at)], sizeof(T));
    return v;
}

// Counts and block sizes that OpenVDB would trust: each is refused by the pre-check with a
// message that names it (OpenVDB itself loops on the tile count for tens of seconds and
// allocates the zip block size).
TEST(VdbReader, CorruptTreeCountsAndBlockSizesAreRefused) {
    io::initialize();
    TempFolder tmp;
    openvdb::FloatGrid::Ptr g = knownFloatGrid("density", 1.0f);
    g->setGridClass(openvdb::GRID_UNKNOWN);  // OpenVDB writes no fog volume with zip
    struct Case {
        std::uint32_t compression;
        std::string what;
        std::string expected;
    } cases[] = {
        {openvdb::io::COMPRESS_NONE, "tiles", "root node claims 2147483648 tiles"},
        {openvdb::io::COMPRESS_NONE, "children", "root node claims"},
        {openvdb::io::COMPRESS_NONE, "metadata", "the grid metadata claims"},
        {openvdb::io::COMPRESS_ZIP, "block", "zip block of 400000000000000000 bytes"},
        {openvdb::io::COMPRESS_BLOSC, "block", "blosc block of 400000000000000000 bytes"},
        {openvdb::io::COMPRESS_BLOSC, "blosc header", "blosc block of"},
        {openvdb::io::COMPRESS_ZIP, "raw size", "uncompressed block of"},
    };
    int n = 0;
    for (const Case& c : cases) {
        SCOPED_TRACE(c.what + " " + std::to_string(c.compression));
        const std::string path = tmp.file("c" + std::to_string(n++) + ".vdb");
        openvdb::io::File f(path);
        f.setCompression(c.compression);
        f.write({g});
        const io::VdbFileLayout layout = io::precheckVdbFile(path);  // valid before the change
        const io::GridDescriptorInfo& gd = layout.grids.at(0);
        std::string bytes = readBytes(path);
        const std::int64_t topo = gd.topologyStart;
        // Topology: int32 buffer count, float background, uint32 tiles, uint32 children, then
        // the first child: its origin and two 4096-byte masks, a byte for the inactive values,
        // then the first value block (with an int64 size when compressed).
        const std::int64_t tilesAt = topo + 8, childrenAt = topo + 12;
        ASSERT_EQ(peek<std::uint32_t>(bytes, tilesAt), 0u);
        ASSERT_EQ(peek<std::uint32_t>(bytes, childrenAt), 2u);  // the grid's two root children
        const std::int64_t blockAt = topo + 16 + 12 + 2 * 4096 + 1;
        if (c.what == "tiles") {
            poke<std::uint32_t>(bytes, tilesAt, 0x80000000u);
        } else if (c.what == "children") {
            poke<std::uint32_t>(bytes, childrenAt, peek<std::uint32_t>(bytes, childrenAt) | 0x100);
        } else if (c.what == "metadata") {
            const std::int64_t countAt = gd.gridPos + 4;  // after the compression flags
            poke<std::uint32_t>(bytes, countAt, peek<std::uint32_t>(bytes, countAt) | 0x100000);
        } else if (c.what == "block") {
            ASSERT_GT(peek<std::int64_t>(bytes, blockAt), 0);
            poke<std::int64_t>(bytes, blockAt, 400000000000000000);
        } else if (c.what == "blosc header") {
            // The uncompressed size inside the blosc header (byte 4 of the block's data).
            poke<std::uint32_t>(bytes, blockAt + 8 + 4, 1u << 20);
        } else if (c.what == "raw size") {
            poke<std::int64_t>(bytes, blockAt, -12345);
        }
        const std::string path2 = tmp.file("c" + std::to_string(n++) + ".vdb");
        writeBytes(path2, bytes);
        const std::string msg = inputErrorOf([&] { io::listGrids(path2); });
        EXPECT_CONTAINS(msg, c.expected);
        EXPECT_LT(msg.size(), 400u);
    }
}

// A flipped bit in the count of the grid metadata of the Blender smoke: OpenVDB reads a
// million entries from the tree's bytes, allocating strings of garbage lengths for 10 s.
TEST(VdbReader, RealFileWithAFlippedMetadataCountIsRefused) {
    const std::string real = realFile("smoke_blender_openusd_000003.vdb");
    REQUIRE_REAL_FILE(real);
    std::string bytes = readBytes(real);
    bytes[130] = static_cast<char>(bytes[130] ^ 0x10);
    TempFolder tmp;
    const std::string path = tmp.file("flipped.vdb");
    writeBytes(path, bytes);
    EXPECT_CONTAINS(inputErrorOf([&] { io::listGrids(path); }),
                    "the grid metadata claims 1048585 entries");
}

// Files written as a stream have no offsets: the walk finds each grid's end itself, and for
// OpenVDB-written files the last grid ends exactly at the end of the file.
TEST(VdbReader, PrecheckWalksFilesWrittenAsAStream) {
    TempFolder tmp;
    int n = 0;
    for (const WrittenCase& c : openVdbWrittenCases()) {
        openvdb::GridCPtrVec grids;
        for (const openvdb::GridBase::ConstPtr& g : c.grids) {
            if (!g->isType<openvdb::BoolGrid>() && !g->isType<openvdb::MaskGrid>())
                grids.push_back(g);
        }
        SCOPED_TRACE(c.name);
        const std::string path = tmp.file("stream" + std::to_string(n++) + ".vdb");
        {
            std::ofstream out(path, std::ios::binary);
            openvdb::io::Stream s(out);
            s.setCompression(c.compression);
            s.write(grids);
        }
        const io::VdbFileLayout layout = io::precheckVdbFile(path);
        EXPECT_FALSE(layout.hasGridOffsets);
        ASSERT_EQ(layout.streamedGrids.size(), grids.size());
        EXPECT_EQ(layout.streamedGrids.back().endPos, static_cast<std::int64_t>(layout.fileBytes));
        EXPECT_EQ(io::listGrids(path).size(), grids.size());
    }
}
