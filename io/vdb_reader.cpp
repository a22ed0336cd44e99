#include "io/vdb_reader.h"

#include "io/errors.h"

#include <openvdb/io/File.h>
#include <openvdb/io/GridDescriptor.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <type_traits>

namespace vdbmarch::io {

namespace {

namespace fs = std::filesystem;

/// Longest part of an OpenVDB exception message that goes into our own messages.
constexpr std::size_t kMaxReasonChars = 200;
/// Longest grid list that goes into an error message.
constexpr std::size_t kMaxListedGrids = 16;
/// OpenVDB's suffix on a descriptor's type name for grids saved as 16-bit floats.
constexpr const char* kHalfFloatSuffix = "_HalfFloat";
/// Oldest file format that OpenVDB 10 reads grid metadata from (NODE_MASK_COMPRESSION).
constexpr std::uint32_t kOldestFormatVersion = 222;
/// File format from which a grid descriptor carries an instance parent name.
constexpr std::uint32_t kGridInstancingVersion = 216;
/// Sanity bound on names and type names in the header (real ones are a few dozen bytes).
constexpr std::uint32_t kMaxNameBytes = 1u << 16;

/// Collapses line breaks and cuts a library message down to a short reason.
std::string shortReason(const char* what) {
    std::string s = (what && *what) ? what : "unknown error";
    for (char& c : s) {
        if (c == '\n' || c == '\r' || c == '\t')
            c = ' ';
    }
    while (!s.empty() && s.back() == ' ')
        s.pop_back();
    if (s.size() > kMaxReasonChars) {
        s.resize(kMaxReasonChars);
        s += "...";
    }
    return s;
}

[[noreturn]] void throwUnreadable(const std::string& path, const std::string& reason) {
    MC_THROW(InputError, "'", path, "' is not a readable VDB file: ", reason);
}

/// Runs `body`, turning every exception that OpenVDB (or the standard library under it) throws
/// into an InputError that names the path. Our own errors pass through unchanged.
template <typename Body>
auto guardOpenVdb(const std::string& path, Body&& body) -> decltype(body()) {
    try {
        return body();
    } catch (const InputError&) {
        throw;
    } catch (const IoError&) {
        throw;
    } catch (const openvdb::Exception& e) {
        throwUnreadable(path, shortReason(e.what()));
    } catch (const std::bad_alloc&) {
        throwUnreadable(path, "out of memory while reading (corrupt sizes?)");
    } catch (const std::exception& e) {
        throwUnreadable(path, shortReason(e.what()));
    }
}

/// The path names a regular file that can be opened for reading; returns its size.
std::uint64_t checkRegularFile(const std::string& path) {
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    if (ec || !fs::exists(st)) {
        if (ec && ec != std::errc::no_such_file_or_directory) {
            MC_THROW(InputError, "cannot open '", path, "': ", ec.message());
        }
        MC_THROW(InputError, "cannot open '", path, "': no such file");
    }
    if (fs::is_directory(st))
        MC_THROW(InputError, "cannot open '", path, "': is a directory");
    if (!fs::is_regular_file(st)) {
        MC_THROW(InputError, "cannot open '", path, "': not a regular file");
    }
    const std::uintmax_t size = fs::file_size(path, ec);
    if (ec)
        MC_THROW(InputError, "cannot open '", path, "': ", ec.message());
    return static_cast<std::uint64_t>(size);
}

/// Reads the header of a file with bounds checks against the file's size, so that a
/// truncated or corrupt header is reported instead of read past.
class BoundedReader {
  public:
    BoundedReader(std::ifstream& in, std::uint64_t size, const std::string& path)
        : in_(in), size_(size), path_(path) {}

    std::uint64_t pos() const { return pos_; }
    std::uint64_t remaining() const { return size_ - pos_; }

    void read(void* dst, std::uint64_t n, const char* what) {
        if (n > remaining())
            truncated(what);
        in_.read(static_cast<char*>(dst), static_cast<std::streamsize>(n));
        if (!in_)
            MC_THROW(InputError, "cannot read '", path_, "': ", std::strerror(errno));
        pos_ += n;
    }

    template <typename T>
    T pod(const char* what) {
        static_assert(std::is_trivially_copyable_v<T>);
        T v{};
        read(&v, sizeof(T), what);
        return v;
    }

    /// OpenVDB string: uint32 length, then that many bytes.
    std::string str(const char* what) {
        const auto n = pod<std::uint32_t>(what);
        if (n > remaining())
            truncated(what);
        if (n > kMaxNameBytes)
            corrupt(detail::concat(what, " of ", n, " bytes"));
        std::string s(n, '\0');
        if (n > 0)
            read(s.data(), n, what);
        return s;
    }

    void skip(std::uint64_t n, const char* what) { seek(pos_ + n, what, n > remaining()); }

    void seek(std::uint64_t to, const char* what, bool pastEnd = false) {
        if (pastEnd || to > size_)
            truncated(what);
        in_.seekg(static_cast<std::streamoff>(to));
        if (!in_)
            MC_THROW(InputError, "cannot read '", path_, "': ", std::strerror(errno));
        pos_ = to;
    }

    [[noreturn]] void truncated(const char* what) const {
        throwUnreadable(
            path_, detail::concat("truncated (file of ", size_, " bytes ends inside ", what, ")"));
    }
    [[noreturn]] void corrupt(const std::string& what) const {
        throwUnreadable(path_, "corrupt or truncated header (" + what + ")");
    }

  private:
    std::ifstream& in_;
    std::uint64_t size_;
    std::uint64_t pos_ = 0;
    const std::string& path_;
};

/// Skips a MetaMap: int32 count, then per entry name, type name and a size-prefixed value.
void skipMetaMap(BoundedReader& r, const char* what) {
    const auto count = r.pod<std::uint32_t>(what);
    // Each entry takes at least 12 bytes (three length fields).
    if (count > r.remaining() / 12)
        r.corrupt(detail::concat(what, " claims ", count, " entries"));
    for (std::uint32_t i = 0; i < count; ++i) {
        r.str(what);  // name
        r.str(what);  // type name
        const auto bytes = r.pod<std::uint32_t>(what);
        r.skip(bytes, what);
    }
}

/// Names of a file's grids with their value types, for error messages.
struct NamedType {
    std::string name;
    std::string valueType;
    bool isFloatGrid = false;  ///< exactly openvdb::FloatGrid (what the renderer takes)
};

std::string listForMessage(const std::vector<NamedType>& grids) {
    if (grids.empty())
        return "none";
    std::string s;
    for (std::size_t i = 0; i < grids.size() && i < kMaxListedGrids; ++i) {
        if (i > 0)
            s += ", ";
        s += grids[i].name + " (" + grids[i].valueType + ")";
    }
    if (grids.size() > kMaxListedGrids) {
        s += detail::concat(" and ", grids.size() - kMaxListedGrids, " more");
    }
    return s;
}

/// An open file together with its grid names in file order.
struct OpenFile {
    explicit OpenFile(const std::string& path) : file(path) {}
    openvdb::io::File file;
    std::vector<std::string> names;  ///< lookup names ("name" or "name[N]"), file order
};

/// Checks the path, pre-checks the layout and opens the file, by default without delayed
/// loading: delayed loading maps the file, and a later change or truncation of the file would
/// then fault in the renderer instead of failing here. Only a host budget asks for it.
std::unique_ptr<OpenFile> openChecked(const std::string& path, bool delayedLoading = false) {
    initialize();
    const VdbFileLayout layout = precheckVdbFile(path);
    auto of = std::make_unique<OpenFile>(path);
    guardOpenVdb(path, [&] {
#ifdef OPENVDB_USE_DELAYED_LOADING
        of->file.setCopyMaxBytes(0);
#endif
        of->file.open(delayedLoading);
    });
    if (!layout.grids.empty()) {
        for (const GridDescriptorInfo& gd : layout.grids)
            of->names.push_back(gd.name);
    } else {
        // No descriptor table from the pre-check (a stream saved to a file, or a newer
        // format): take OpenVDB's order, which is by name.
        for (auto it = of->file.beginName(); it != of->file.endName(); ++it) {
            of->names.push_back(it.gridName());
        }
    }
    return of;
}

std::vector<NamedType> namedTypes(const std::string& path, OpenFile& of) {
    return guardOpenVdb(path, [&] {
        std::vector<NamedType> out;
        for (const std::string& name : of.names) {
            openvdb::GridBase::Ptr meta = of.file.readGridMetadata(name);
            out.push_back({name, meta->valueType(), meta->isType<openvdb::FloatGrid>()});
        }
        return out;
    });
}

}  // namespace

void initialize() {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

VdbFileLayout precheckVdbFile(const std::string& path) {
    VdbFileLayout layout;
    layout.fileBytes = checkRegularFile(path);

    std::ifstream in(path, std::ios::binary);
    if (!in)
        MC_THROW(InputError, "cannot open '", path, "': ", std::strerror(errno));

    // 1) Magic number: OPENVDB_MAGIC stored as a little-endian int64 (" BDV" and four zeros).
    if (layout.fileBytes < 8)
        MC_THROW(InputError, "'", path, "' is not a VDB file");
    unsigned char magic[8] = {};
    in.read(reinterpret_cast<char*>(magic), sizeof(magic));
    if (!in)
        MC_THROW(InputError, "cannot read '", path, "': ", std::strerror(errno));
    std::int64_t magicValue = 0;
    for (int i = 7; i >= 0; --i)
        magicValue = (magicValue << 8) | magic[i];
    if (magicValue != static_cast<std::int64_t>(openvdb::OPENVDB_MAGIC)) {
        MC_THROW(InputError, "'", path, "' is not a VDB file");
    }

    BoundedReader r(in, layout.fileBytes, path);
    r.seek(8, "the header");

    // 2) Header (Archive::readHeader): format version, library version, offsets flag, UUID.
    layout.formatVersion = r.pod<std::uint32_t>("the header");
    if (layout.formatVersion < kOldestFormatVersion) {
        throwUnreadable(
            path, detail::concat("file format version ", layout.formatVersion, " is older than ",
                                 kOldestFormatVersion, ", which this OpenVDB no longer reads"));
    }
    if (layout.formatVersion > openvdb::OPENVDB_FILE_VERSION) {
        // A newer format may lay out its header differently; leave it to OpenVDB.
        layout.hasGridOffsets = false;
        return layout;
    }
    r.pod<std::uint32_t>("the header");  // library major version
    r.pod<std::uint32_t>("the header");  // library minor version
    layout.hasGridOffsets = r.pod<char>("the header") != 0;
    r.skip(36, "the header");  // UUID as 36 ASCII characters

    // 3) File-level metadata.
    skipMetaMap(r, "the file metadata");

    // Without offsets (a stream written to disk) descriptors and data are interleaved.
    if (!layout.hasGridOffsets)
        return layout;

    // 4) Grid descriptors (GridDescriptor::read), each followed by its grid's data up to endPos.
    const auto count = r.pod<std::int32_t>("the grid count");
    if (count < 0 || static_cast<std::uint64_t>(count) > r.remaining() / 32) {
        r.corrupt(detail::concat("grid count ", count));
    }
    for (std::int32_t i = 0; i < count; ++i) {
        GridDescriptorInfo gd;
        const std::string uniqueName = r.str("a grid descriptor");
        gd.name = openvdb::io::GridDescriptor::nameAsString(uniqueName);
        gd.treeType = r.str("a grid descriptor");
        const std::string suffix = kHalfFloatSuffix;
        if (gd.treeType.size() > suffix.size() &&
            gd.treeType.compare(gd.treeType.size() - suffix.size(), suffix.size(), suffix) == 0) {
            gd.treeType.resize(gd.treeType.size() - suffix.size());
            gd.savedAsHalf = true;
        }
        if (layout.formatVersion >= kGridInstancingVersion)
            r.str("a grid descriptor");
        gd.gridPos = r.pod<std::int64_t>("a grid descriptor");
        gd.blockPos = r.pod<std::int64_t>("a grid descriptor");
        gd.endPos = r.pod<std::int64_t>("a grid descriptor");
        const auto descriptorEnd = static_cast<std::int64_t>(r.pos());
        if (gd.gridPos < descriptorEnd || gd.blockPos < gd.gridPos || gd.endPos < gd.blockPos) {
            r.corrupt(detail::concat("offsets of grid '", gd.name, "' out of order"));
        }
        if (static_cast<std::uint64_t>(gd.endPos) > layout.fileBytes) {
            throwUnreadable(
                path, detail::concat("truncated (grid '", gd.name, "' ends at byte ", gd.endPos,
                                     ", the file has ", layout.fileBytes, " bytes)"));
        }
        r.seek(static_cast<std::uint64_t>(gd.endPos), "grid data");
        layout.grids.push_back(std::move(gd));
    }
    return layout;
}

std::vector<GridSummary> listGrids(const std::string& path) {
    std::unique_ptr<OpenFile> of = openChecked(path);
    return guardOpenVdb(path, [&] {
        std::vector<GridSummary> out;
        for (const std::string& name : of->names) {
            // Reading the whole grid both gives the counts and proves the data is readable.
            const openvdb::GridBase::Ptr grid = of->file.readGrid(name);
            GridSummary s;
            s.name = name;
            s.valueType = grid->valueType();
            s.gridClass = openvdb::GridBase::gridClassToString(grid->getGridClass());
            s.indexBBox = grid->evalActiveVoxelBoundingBox();
            const openvdb::math::Transform& xform = grid->constTransform();
            s.voxelSize = xform.voxelSize();
            s.uniformVoxels = xform.hasUniformScale();
            if (!s.indexBBox.empty()) {
                const openvdb::BBoxd box(s.indexBBox.min().asVec3d() - openvdb::Vec3d(0.5),
                                         s.indexBBox.max().asVec3d() + openvdb::Vec3d(0.5));
                s.worldBBox = xform.indexToWorld(box);
            }
            const openvdb::TreeBase& tree = grid->constBaseTree();
            s.activeVoxels = tree.activeVoxelCount();
            s.activeTiles = tree.activeTileCount();
            s.leafNodes = tree.leafCount();
            s.memoryBytes = grid->memUsage();
            out.push_back(std::move(s));
        }
        return out;
    });
}

openvdb::FloatGrid::Ptr readFloatGrid(const std::string& path,
                                      const std::string& gridName,
                                      bool delayedLoading) {
    std::unique_ptr<OpenFile> of = openChecked(path, delayedLoading);
    const std::vector<NamedType> grids = namedTypes(path, *of);

    std::string chosen;
    if (gridName.empty()) {
        const auto it = std::find_if(grids.begin(), grids.end(),
                                     [](const NamedType& g) { return g.isFloatGrid; });
        if (it == grids.end()) {
            MC_THROW(InputError, "'", path, "' has no float grid; grids: ", listForMessage(grids));
        }
        chosen = it->name;
    } else {
        const bool known = guardOpenVdb(path, [&] { return of->file.hasGrid(gridName); });
        if (!known) {
            MC_THROW(InputError, "no grid named '", gridName, "' in '", path,
                     "'; grids: ", listForMessage(grids));
        }
        chosen = gridName;
    }

    return guardOpenVdb(path, [&] {
        const openvdb::GridBase::Ptr meta = of->file.readGridMetadata(chosen);
        if (!meta->isType<openvdb::FloatGrid>()) {
            MC_THROW(InputError, "grid '", chosen, "' in '", path, "' is a ", meta->valueType(),
                     " grid; vdbmarch renders scalar float grids");
        }
        openvdb::FloatGrid::Ptr grid =
            openvdb::gridPtrCast<openvdb::FloatGrid>(of->file.readGrid(chosen));
        if (!grid)
            throwUnreadable(path, "grid '" + chosen + "' could not be read as float");
        return grid;
    });
}

}  // namespace vdbmarch::io
