#include "io/vdb_reader.h"

#include "base/errors.h"
#include "io/vdb_precheck.h"

#include <openvdb/io/File.h>

#include <algorithm>
#include <exception>
#include <memory>
#include <mutex>
#include <utility>

namespace vdbmarch::io {

namespace {

/// Longest part of an OpenVDB exception message that goes into our own messages.
constexpr std::size_t kMaxReasonChars = 200;
/// Longest grid list that goes into an error message.
constexpr std::size_t kMaxListedGrids = 16;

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
        throwUnreadableVdb(path, shortReason(e.what()));
    } catch (const std::bad_alloc&) {
        throwUnreadableVdb(path, "out of memory while reading (corrupt sizes?)");
    } catch (const std::exception& e) {
        throwUnreadableVdb(path, shortReason(e.what()));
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
        // No descriptor table from the pre-check (a stream saved to a file): take
        // OpenVDB's order, which is by name.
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
            throwUnreadableVdb(path, "grid '" + chosen + "' could not be read as float");
        return grid;
    });
}

}  // namespace vdbmarch::io
