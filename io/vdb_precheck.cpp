// The structural pre-check of a .vdb file (io/vdb_precheck.h): a bounded walk of the file's
// layout before OpenVDB, which trusts every count and size it reads, parses it.
#include "io/vdb_precheck.h"

#include "base/errors.h"

#include <openvdb/io/GridDescriptor.h>
#include <openvdb/openvdb.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <type_traits>
#include <utility>

namespace vdbmarch::io {

namespace {

namespace fs = std::filesystem;
/// OpenVDB's suffix on a descriptor's type name for grids saved as 16-bit floats.
constexpr const char* kHalfFloatSuffix = "_HalfFloat";
/// Oldest file format that OpenVDB 10 reads grid metadata from (NODE_MASK_COMPRESSION).
constexpr std::uint32_t kOldestFormatVersion = 222;
/// File format from which a grid descriptor carries an instance parent name.
constexpr std::uint32_t kGridInstancingVersion = 216;
/// Sanity bound on names and type names in the header (real ones are a few dozen bytes).
constexpr std::uint32_t kMaxNameBytes = 1u << 16;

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

/// Reads a file with bounds checks against an end offset (the file's size, or the end of the
/// part being checked), so that a truncated or corrupt file is reported instead of read past.
/// Skips only move the position; bytes come through a window of the file, so a walk over many
/// small records with gaps in between costs few system calls.
class BoundedReader {
  public:
    BoundedReader(std::ifstream& in, std::uint64_t size, const std::string& path)
        : in_(in), size_(size), end_(size), path_(path) {}

    std::uint64_t pos() const { return pos_; }
    std::uint64_t end() const { return end_; }
    std::uint64_t remaining() const { return end_ - pos_; }
    const std::string& path() const { return path_; }

    /// Limits reading to [pos, end) of the file; `end` is at most the file's size.
    void setEnd(std::uint64_t end) { end_ = std::min(end, size_); }

    void read(void* dst, std::uint64_t n, const char* what) {
        if (n > remaining())
            truncated(what);
        auto* out = static_cast<char*>(dst);
        while (n > 0) {
            if (pos_ < windowStart_ || pos_ >= windowStart_ + windowBytes_)
                fill();
            const std::uint64_t at = pos_ - windowStart_;
            const std::uint64_t take = std::min<std::uint64_t>(n, windowBytes_ - at);
            std::memcpy(out, window_.data() + at, take);
            out += take;
            pos_ += take;
            n -= take;
        }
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

    void skip(std::uint64_t n, const char* what) {
        if (n > remaining())
            truncated(what);
        pos_ += n;
    }

    void seek(std::uint64_t to, const char* what) {
        if (to > end_)
            truncated(what);
        pos_ = to;
    }

    [[noreturn]] void truncated(const char* what) const {
        if (end_ < size_) {
            throwUnreadableVdb(path_, detail::concat("corrupt (", what, " runs past byte ", end_,
                                                     ", the end of its part of the file)"));
        }
        throwUnreadableVdb(
            path_, detail::concat("truncated (file of ", size_, " bytes ends inside ", what, ")"));
    }
    [[noreturn]] void corrupt(const std::string& what) const {
        throwUnreadableVdb(path_, "corrupt or truncated header (" + what + ")");
    }

  private:
    static constexpr std::uint64_t kWindowBytes = 1u << 16;

    void fill() {
        window_.resize(kWindowBytes);
        windowStart_ = pos_;
        windowBytes_ = std::min<std::uint64_t>(kWindowBytes, size_ - pos_);
        in_.clear();
        in_.seekg(static_cast<std::streamoff>(pos_));
        in_.read(window_.data(), static_cast<std::streamsize>(windowBytes_));
        if (!in_)
            MC_THROW(InputError, "cannot read '", path_, "': ", std::strerror(errno));
    }

    std::ifstream& in_;
    std::uint64_t size_;
    std::uint64_t end_;
    std::uint64_t pos_ = 0;
    std::vector<char> window_;
    std::uint64_t windowStart_ = 0;
    std::uint64_t windowBytes_ = 0;
    const std::string& path_;
};

/// Size of the value of a metadata type that OpenVDB reads with a fixed size, whatever size the
/// file gives (TypedMetadata<T>::readValue ignores it); 0 for types read with the stored size.
std::uint32_t fixedMetadataBytes(const std::string& type) {
    static const std::pair<const char*, std::uint32_t> kSizes[] = {
        {"bool", 1},   {"int32", 4},  {"int64", 8},  {"float", 4},  {"double", 8}, {"vec2i", 8},
        {"vec2s", 8},  {"vec2d", 16}, {"vec3i", 12}, {"vec3s", 12}, {"vec3d", 24}, {"vec4i", 16},
        {"vec4s", 16}, {"vec4d", 32}, {"mat4s", 64}, {"mat4d", 128}};
    for (const auto& [name, bytes] : kSizes) {
        if (type == name)
            return bytes;
    }
    return 0;
}

/// OpenVDB type name of the metadata that holds per-leaf sizes for delayed loading.
constexpr const char* kDelayedLoadMetadataType = "__delayedload";
/// Blosc's chunk header: version, flags and type size, then uncompressed, block and compressed
/// sizes as little-endian uint32 at bytes 4, 8 and 12.
constexpr std::uint32_t kBloscHeaderBytes = 16;

struct BloscHeader {
    std::uint32_t uncompressedBytes = 0;
    std::uint32_t compressedBytes = 0;
};

BloscHeader readBloscHeader(BoundedReader& r, const char* what) {
    unsigned char h[kBloscHeaderBytes];
    r.read(h, sizeof(h), what);
    auto u32 = [&](int at) {
        return std::uint32_t(h[at]) | std::uint32_t(h[at + 1]) << 8 |
               std::uint32_t(h[at + 2]) << 16 | std::uint32_t(h[at + 3]) << 24;
    };
    return {u32(4), u32(12)};
}

/// Slack allowed between the bytes a blosc block of delayed-load metadata holds and the bytes
/// its leaves need: OpenVDB pads small inputs before compressing them.
constexpr std::uint64_t kBloscPaddingBytes = 4096;

/// Checks the value of a delayed-load metadata entry of `bytes` bytes and returns the number of
/// leaves it describes. OpenVDB sizes two per-leaf arrays by that count before it reads them
/// (a flipped high bit: 2^31 leaves, 18 GB) and decompresses blosc data without a bound on its
/// input.
std::uint32_t checkDelayedLoadMetadata(BoundedReader& r, std::uint32_t bytes) {
    if (bytes == 0)
        return 0;
    const char* what = "delayed-load metadata";
    const std::uint64_t fileEnd = r.end();
    r.setEnd(std::min<std::uint64_t>(fileEnd, r.pos() + bytes));
    const auto count = r.pod<std::uint32_t>(what);
    // Per leaf: a one-byte mask kind, then an eight-byte compressed size.
    for (const std::uint64_t elementBytes : {1u, 8u}) {
        const std::uint64_t need = count * elementBytes;
        const auto stored = r.pod<std::uint32_t>(what);
        if (elementBytes == 8 && stored == std::numeric_limits<std::uint32_t>::max())
            break;  // no compressed sizes
        if (stored == 0) {
            if (need > r.remaining())
                r.corrupt(detail::concat(what, " claims ", count, " leaves in ", bytes, " bytes"));
            r.skip(need, what);
            continue;
        }
        if (stored < kBloscHeaderBytes || stored > r.remaining())
            r.corrupt(detail::concat(what, " block of ", stored, " bytes"));
        const std::uint64_t start = r.pos();
        const BloscHeader h = readBloscHeader(r, what);
        if (h.uncompressedBytes < need || h.uncompressedBytes > need + kBloscPaddingBytes ||
            h.compressedBytes > stored) {
            r.corrupt(detail::concat(what, " block sizes do not match ", count, " leaves"));
        }
        r.seek(start + stored, what);
    }
    r.setEnd(fileEnd);
    return count;
}

/// Skips a MetaMap the way OpenVDB reads it: int32 count, then per entry name, type name and a
/// size-prefixed value (of which OpenVDB reads a fixed size for the fixed-size types). Returns
/// the leaf count of its delayed-load metadata, -1 when it has none.
std::int64_t skipMetaMap(BoundedReader& r, const char* what) {
    std::int64_t delayedLoadLeaves = -1;
    const auto count = r.pod<std::uint32_t>(what);
    // Each entry takes at least 12 bytes (three length fields).
    if (count > r.remaining() / 12)
        r.corrupt(detail::concat(what, " claims ", count, " entries"));
    for (std::uint32_t i = 0; i < count; ++i) {
        r.str(what);  // name
        const std::string type = r.str(what);
        const auto bytes = r.pod<std::uint32_t>(what);
        const std::uint32_t fixed = fixedMetadataBytes(type);
        if (type == kDelayedLoadMetadataType) {
            const std::uint64_t start = r.pos();
            delayedLoadLeaves = checkDelayedLoadMetadata(r, bytes);
            r.seek(start, what);
        }
        r.skip(fixed > 0 ? fixed : bytes, what);
    }
    return delayedLoadLeaves;
}

/// Skips a grid transform (math::Transform::read): the map's type name, then its fixed-size
/// data; a frustum map carries a second map. Returns false for a map type it does not know
/// (OpenVDB refuses those itself).
bool skipTransform(BoundedReader& r, int depth = 0) {
    const char* what = "the grid transform";
    const std::string type = r.str(what);
    constexpr std::uint64_t kVec3d = 24;
    if (type == "AffineMap" || type == "UnitaryMap") {
        r.skip(128, what);  // Mat4d
    } else if (type == "ScaleMap" || type == "UniformScaleMap") {
        r.skip(5 * kVec3d, what);
    } else if (type == "TranslationMap") {
        r.skip(kVec3d, what);
    } else if (type == "ScaleTranslateMap" || type == "UniformScaleTranslateMap") {
        r.skip(6 * kVec3d, what);
    } else if (type == "NonlinearFrustumMap" && depth == 0) {
        r.skip(2 * kVec3d + 2 * sizeof(double), what);  // bounding box, taper, depth
        return skipTransform(r, depth + 1);
    } else {
        return false;
    }
    return true;
}

/// The shape of a tree type as the walk of its topology needs it.
struct TreeShape {
    std::uint32_t valueBytes = 0;  ///< sizeof the value type
    std::uint32_t halfBytes = 0;   ///< bytes of a value saved as half floats; 0: not a real type
    bool standardLeafBuffers = false;  ///< leaf buffers are compressed value arrays
    std::vector<int> log2Dims;         ///< internal nodes from the top, then the leaf
};

/// Parses "Tree_<value type>_<log2 dims...>"; false for trees the walk does not know.
bool parseTreeShape(const std::string& treeType, TreeShape& shape) {
    static const struct {
        const char* name;
        std::uint32_t valueBytes, halfBytes;
        bool standardLeafBuffers;
    } kTypes[] = {{"float", 4, 2, true},  {"double", 8, 2, true}, {"int32", 4, 0, true},
                  {"int64", 8, 0, true},  {"vec3s", 12, 6, true}, {"vec3d", 24, 6, true},
                  {"vec3i", 12, 0, true}, {"bool", 1, 0, false},  {"mask", 1, 0, false}};
    const std::string prefix = "Tree_";
    if (treeType.compare(0, prefix.size(), prefix) != 0)
        return false;
    std::vector<std::string> parts;
    std::size_t from = prefix.size();
    while (from <= treeType.size()) {
        const std::size_t to = std::min(treeType.find('_', from), treeType.size());
        parts.push_back(treeType.substr(from, to - from));
        from = to + 1;
    }
    if (parts.size() < 3)
        return false;
    const auto type = std::find_if(std::begin(kTypes), std::end(kTypes),
                                   [&](const auto& t) { return parts[0] == t.name; });
    if (type == std::end(kTypes))
        return false;
    shape = {type->valueBytes, type->halfBytes, type->standardLeafBuffers, {}};
    for (std::size_t i = 1; i < parts.size(); ++i) {
        const std::string& p = parts[i];
        if (p.size() != 1 || p[0] < '2' || p[0] > '7')  // NodeMask<1> is laid out apart
            return false;
        shape.log2Dims.push_back(p[0] - '0');
    }
    return true;
}

/// Walks a grid's tree the way OpenVDB 10 reads it (Tree/RootNode/InternalNode/LeafNode
/// readTopology and readBuffers with io::readCompressedValues), reading only the counts, masks
/// and block sizes, and bounding each by the bytes left in the grid's part of the file. OpenVDB
/// itself trusts them: a tile count of 2^31 in a root node makes it loop that often on a
/// failed stream, and a zip or blosc block size makes it allocate that many bytes.
class TreeWalk {
  public:
    TreeWalk(BoundedReader& r,
             const TreeShape& shape,
             std::uint32_t compression,
             bool savedAsHalf,
             const std::string& gridName)
        : r_(r), shape_(shape), compression_(compression), gridName_(gridName) {
        elementBytes_ = (savedAsHalf && shape.halfBytes > 0) ? shape.halfBytes : shape.valueBytes;
        halfReader_ = savedAsHalf && shape.halfBytes > 0;
    }

    /// Walks the topology, which ends at or before the current end of the reader.
    void topology() {
        r_.pod<std::int32_t>("the tree");  // buffer count (OpenVDB only warns if it is not 1)
        r_.skip(shape_.valueBytes, "the root node");  // background
        const auto tiles = r_.pod<std::uint32_t>("the root node");
        const auto children = r_.pod<std::uint32_t>("the root node");
        const std::uint64_t tileBytes = 3 * 4 + shape_.valueBytes + 1;
        if (tiles > r_.remaining() / tileBytes)
            bad(detail::concat("root node claims ", tiles, " tiles"));
        r_.skip(tiles * tileBytes, "the root node");
        // A child takes at least its origin and two masks.
        const std::uint64_t childBytes = 3 * 4 + 2 * maskBytes(0);
        if (children > r_.remaining() / childBytes)
            bad(detail::concat("root node claims ", children, " children"));
        const std::int32_t childMask = ~((1 << totalLog2(0)) - 1);
        std::array<std::int32_t, 3> last{};
        for (std::uint32_t i = 0; i < children; ++i) {
            std::array<std::int32_t, 3> origin{};
            r_.read(origin.data(), sizeof(origin), "the root node");
            for (std::int32_t& c : origin)
                c &= childMask;
            // OpenVDB keeps root children in a map by origin and reads their buffers in that
            // order; a file lists them so. Out of order or twice (a corrupt origin), the buffer
            // walk would not follow OpenVDB's, so it is left out.
            if (i > 0 && !(last < origin))
                leavesInFileOrder_ = false;
            last = origin;
            internalTopology(0);
        }
    }

    std::size_t leaves() const { return leafActive_.size(); }

    /// Walks the leaf buffers from the current position up to the reader's end.
    /// Returns false where the walk cannot follow OpenVDB's (it then stops at the start).
    bool buffers() {
        if (!shape_.standardLeafBuffers || !leavesInFileOrder_)
            return false;
        const std::uint32_t leafValues = 1u << (3 * shape_.log2Dims.back());
        for (const std::uint32_t active : leafActive_) {
            r_.skip(leafValues / 8, "a leaf node");  // value mask (OpenVDB uses the topology's)
            compressedValues(leafValues, active, "a leaf node");
        }
        return true;
    }

  private:
    int levels() const { return static_cast<int>(shape_.log2Dims.size()); }
    std::uint64_t maskBytes(int level) const {
        return (std::uint64_t{1} << (3 * shape_.log2Dims[level])) / 8;
    }
    int totalLog2(int level) const {
        int total = 0;
        for (int l = level; l < levels(); ++l)
            total += shape_.log2Dims[l];
        return total;
    }

    [[noreturn]] void bad(const std::string& what) const {
        throwUnreadableVdb(r_.path(), "corrupt grid '" + gridName_ + "' (" + what + ")");
    }

    static std::uint64_t countOn(const std::vector<std::uint64_t>& mask) {
        std::uint64_t n = 0;
        for (std::uint64_t w : mask)
            n += static_cast<std::uint64_t>(__builtin_popcountll(w));
        return n;
    }

    void internalTopology(int level) {
        const char* what = "an internal node";
        const std::uint64_t bytes = maskBytes(level);
        std::vector<std::uint64_t> childMask(bytes / 8), valueMask(bytes / 8);
        r_.read(childMask.data(), bytes, what);
        r_.read(valueMask.data(), bytes, what);
        compressedValues(bytes * 8, countOn(valueMask), what);
        const bool leafChildren = level + 2 == levels();
        for (std::size_t w = 0; w < childMask.size(); ++w) {
            for (std::uint64_t word = childMask[w]; word != 0; word &= word - 1) {
                if (leafChildren) {
                    const std::uint64_t leafBytes = maskBytes(level + 1);
                    std::vector<std::uint64_t> leafMask(leafBytes / 8);
                    r_.read(leafMask.data(), leafBytes, "a leaf node");
                    leafActive_.push_back(static_cast<std::uint32_t>(countOn(leafMask)));
                } else {
                    internalTopology(level + 1);
                }
            }
        }
    }

    /// io::readCompressedValues for `count` values of which `active` are active.
    void compressedValues(std::uint64_t count, std::uint64_t active, const char* what) {
        const auto kind = r_.pod<std::int8_t>(what);  // which inactive values follow
        if (kind == 2 || kind == 4 || kind == 5)
            r_.skip(shape_.valueBytes, what);  // saved at full size even in half-float files
        if (kind == 5)
            r_.skip(shape_.valueBytes, what);
        if (kind == 3 || kind == 4 || kind == 5)
            r_.skip(count / 8, what);  // selection mask
        const bool maskCompressed = compression_ & openvdb::io::COMPRESS_ACTIVE_MASK;
        const std::uint64_t n = (maskCompressed && kind != 6) ? active : count;
        if (halfReader_ && n == 0)
            return;  // io::HalfReader reads nothing for no values
        dataBlock(n * elementBytes_, what);
    }

    /// io::readData: a zip or blosc block with its int64 size (negative: stored uncompressed),
    /// or the raw values.
    void dataBlock(std::uint64_t expected, const char* what) {
        const bool blosc = compression_ & openvdb::io::COMPRESS_BLOSC;
        const bool zip = compression_ & openvdb::io::COMPRESS_ZIP;
        if (!blosc && !zip) {
            r_.skip(expected, what);
            return;
        }
        const auto stored = r_.pod<std::int64_t>(what);
        const char* codec = blosc ? "blosc" : "zip";
        if (stored <= 0) {
            if (stored == std::numeric_limits<std::int64_t>::min() ||
                static_cast<std::uint64_t>(-stored) != expected) {
                bad(detail::concat("uncompressed block of ", stored == 0 ? 0 : -stored,
                                   " bytes where ", expected, " belong"));
            }
            r_.skip(expected, what);
            return;
        }
        const auto bytes = static_cast<std::uint64_t>(stored);
        if (bytes > r_.remaining()) {
            bad(detail::concat(codec, " block of ", bytes, " bytes, ", r_.remaining(),
                               " bytes left"));
        }
        if (blosc) {
            // Blosc decompresses without a bound on its input: the header inside the block
            // must agree with the block.
            if (bytes < kBloscHeaderBytes)
                bad(detail::concat("blosc block of ", bytes, " bytes"));
            const std::uint64_t start = r_.pos();
            const BloscHeader h = readBloscHeader(r_, what);
            if (h.uncompressedBytes != expected || h.compressedBytes > bytes) {
                bad(detail::concat("blosc block of ", bytes, " bytes holds ", h.compressedBytes,
                                   " -> ", h.uncompressedBytes, " bytes where ", expected,
                                   " belong"));
            }
            r_.seek(start + bytes, what);
        } else {
            r_.skip(bytes, what);
        }
    }

    BoundedReader& r_;
    const TreeShape& shape_;
    std::uint32_t compression_;
    const std::string& gridName_;
    std::uint32_t elementBytes_ = 0;
    bool halfReader_ = false;
    bool leavesInFileOrder_ = true;
    std::vector<std::uint32_t> leafActive_;  ///< active voxels of each leaf, in file order
};

/// Walks one grid's part of the file: compression flags, metadata, transform, tree topology up
/// to blockPos and leaf buffers up to endPos. Throws InputError for what OpenVDB would misread.
/// In a file written as a stream (`streamed`) the grid has no offsets: it starts at gridPos,
/// its buffers follow its topology, and the walk records where it ends in endPos. Returns
/// whether the walk reached the end of the grid's data.
bool checkGridData(BoundedReader& r, GridDescriptorInfo& gd, bool streamed = false) {
    const std::uint64_t fileEnd = r.end();
    if (!streamed)
        r.setEnd(static_cast<std::uint64_t>(gd.isInstance ? gd.endPos : gd.blockPos));
    r.seek(static_cast<std::uint64_t>(gd.gridPos), "grid data");
    const auto compression = r.pod<std::uint32_t>("the grid's compression flags");
    const std::int64_t delayedLoadLeaves = skipMetaMap(r, "the grid metadata");
    if (!skipTransform(r))
        return false;
    if (gd.isInstance) {
        gd.endPos = streamed ? static_cast<std::int64_t>(r.pos()) : gd.endPos;
        return true;
    }
    TreeShape shape;
    if (!parseTreeShape(gd.treeType, shape))
        return false;
    TreeWalk walk(r, shape, compression, gd.savedAsHalf, gd.name);
    gd.topologyStart = static_cast<std::int64_t>(r.pos());
    walk.topology();
    gd.topologyEnd = static_cast<std::int64_t>(r.pos());
    // OpenVDB indexes the delayed-load arrays by leaf without a bound check.
    if (delayedLoadLeaves >= 0 && delayedLoadLeaves != static_cast<std::int64_t>(walk.leaves())) {
        throwUnreadableVdb(
            r.path(),
            detail::concat("corrupt grid '", gd.name, "' (delayed-load metadata for ",
                           delayedLoadLeaves, " leaves, the tree has ", walk.leaves(), ")"));
    }
    if (!streamed) {
        r.setEnd(static_cast<std::uint64_t>(gd.endPos));
        r.seek(static_cast<std::uint64_t>(gd.blockPos), "grid data");
    } else {
        gd.blockPos = gd.topologyEnd;
    }
    const bool walked = walk.buffers();
    if (walked)
        gd.buffersEnd = static_cast<std::int64_t>(r.pos());
    if (streamed && walked)
        gd.endPos = gd.buffersEnd;
    r.setEnd(fileEnd);
    return walked;
}

}  // namespace

void throwUnreadableVdb(const std::string& path, const std::string& reason) {
    MC_THROW(InputError, "'", path, "' is not a readable VDB file: ", reason);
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
        throwUnreadableVdb(
            path, detail::concat("file format version ", layout.formatVersion, " is older than ",
                                 kOldestFormatVersion, ", which this OpenVDB no longer reads"));
    }
    // A newer format version: OpenVDB 10 warns and reads it with the layout of its own
    // version, so the pre-check checks it with that layout too.
    r.pod<std::uint32_t>("the header");  // library major version
    r.pod<std::uint32_t>("the header");  // library minor version
    layout.hasGridOffsets = r.pod<char>("the header") != 0;
    r.skip(36, "the header");  // UUID as 36 ASCII characters

    // 3) File-level metadata.
    skipMetaMap(r, "the file metadata");

    // 4) Grid descriptors (GridDescriptor::read), each followed by its grid's data.
    const auto count = r.pod<std::int32_t>("the grid count");
    if (count < 0 || static_cast<std::uint64_t>(count) > r.remaining() / 32) {
        r.corrupt(detail::concat("grid count ", count));
    }
    auto readDescriptor = [&] {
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
            gd.isInstance = !r.str("a grid descriptor").empty();
        gd.gridPos = r.pod<std::int64_t>("a grid descriptor");
        gd.blockPos = r.pod<std::int64_t>("a grid descriptor");
        gd.endPos = r.pod<std::int64_t>("a grid descriptor");
        return gd;
    };

    // Without offsets (a stream written to disk) each grid's data follows its descriptor, and
    // OpenVDB reads them all when it opens the file. The walk goes as far as it finds the ends.
    if (!layout.hasGridOffsets) {
        for (std::int32_t i = 0; i < count; ++i) {
            GridDescriptorInfo gd = readDescriptor();
            gd.gridPos = static_cast<std::int64_t>(r.pos());
            const bool walked = checkGridData(r, gd, /*streamed=*/true);
            layout.streamedGrids.push_back(gd);
            if (!walked)
                break;
            r.seek(static_cast<std::uint64_t>(gd.endPos), "grid data");
        }
        return layout;
    }

    for (std::int32_t i = 0; i < count; ++i) {
        GridDescriptorInfo gd = readDescriptor();
        const auto descriptorEnd = static_cast<std::int64_t>(r.pos());
        // An instance stores no tree, and OpenVDB's writer leaves its blockPos at 0.
        const std::int64_t blockPos = gd.isInstance && gd.blockPos == 0 ? gd.endPos : gd.blockPos;
        if (gd.gridPos < descriptorEnd || blockPos < gd.gridPos || gd.endPos < blockPos) {
            r.corrupt(detail::concat("offsets of grid '", gd.name, "' out of order"));
        }
        if (static_cast<std::uint64_t>(gd.endPos) > layout.fileBytes) {
            throwUnreadableVdb(
                path, detail::concat("truncated (grid '", gd.name, "' ends at byte ", gd.endPos,
                                     ", the file has ", layout.fileBytes, " bytes)"));
        }
        r.seek(static_cast<std::uint64_t>(gd.endPos), "grid data");
        layout.grids.push_back(std::move(gd));
    }
    const std::uint64_t descriptorsEnd = r.pos();
    for (GridDescriptorInfo& gd : layout.grids)
        checkGridData(r, gd);
    r.setEnd(layout.fileBytes);
    r.seek(descriptorsEnd, "grid data");
    return layout;
}

}  // namespace vdbmarch::io
