// Render statistics: one list (MC_RENDER_STATS below) defines each statistic once, and the
// struct the renderer fills, the --stats text, the --stats-json keys, the merge over the views
// of a tune configuration and the tune table's columns all come from it. The JSON keys are an
// interface: scripts read them, so keep their names.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace vdbmarch::render {

/// What a statistic's number means, and so how the text and tables show it.
enum class StatUnit {
    Name,        ///< a word or a device name
    Count,       ///< a whole number of things
    Seconds,     ///< wall seconds
    Mib,         ///< bytes, shown in MiB
    MibOrNone,   ///< bytes, shown in MiB; 0: no limit
    Bytes,       ///< bytes, shown as they are (small sizes)
    Fraction,    ///< a ratio, shown as a percentage
    PathSource,  ///< "option", "tuned" or "device", shown as what chose the path
};

/// How a statistic combines over the batches of a frame and over the frames (or views) that
/// one report sums (tune's orbit, mergeStats).
enum class StatMerge {
    Same,  ///< a property of the run (device, layout, budget): equal for every frame
    Sum,   ///< counts and times add up
    Max,   ///< peaks and sizes: the largest
};

/// The line of the --stats text a statistic goes on, in the order the lines print.
enum class StatLine { Device, Path, Time, Bricks, Pool, Host, Work, Reads };

/// Where the value lives: RenderStats (what the renderer measures in a frame) or OuterTimes
/// (what the command measures around it).
enum class StatOwner { Frame, Outer };

// One row a statistic: X(owner, type, member, initial value, JSON key, unit, merge, text line,
// text, table header).
//  - text: the statistic's part of its --stats line, "{}" standing for the value shown in its
//    unit; a line is its parts in this order (the first part's leading ", " or " " dropped).
//  - table header: its column's header in tables (tune), naming the unit shown there.
// The order of the rows is the order of the JSON keys.
// clang-format off
#define MC_RENDER_STATS(X) \
    X(Frame, std::string, device, {}, "device", Name, Same, Device, "{}", "device") \
    X(Frame, std::string, path, {}, "path", Name, Same, Path, "{}", "path") \
    X(Frame, std::string, pathSource, {}, "path_source", PathSource, Same, Path, " ({})", "chosen by") \
    X(Frame, std::string, filter, {}, "filter", Name, Same, Path, ", filter {}", "filter") \
    X(Frame, int, brickSize, 0, "brick_size", Count, Same, Path, ", bricks {}^3", "brick") \
    X(Frame, int, haloLo, 0, "halo_lo", Count, Same, Path, " + halo {}", "halo lo") \
    X(Frame, int, haloHi, 0, "halo_hi", Count, Same, Path, "/{}", "halo hi") \
    X(Outer, double, openSeconds, 0.0, "open_seconds", Seconds, Sum, Time, "open {}", "open s") \
    /* covering the topology and extracting voxels */ \
    X(Frame, double, brickSeconds, 0.0, "brick_seconds", Seconds, Sum, Time, ", bricks {}", "brick s") \
    /* OpenCL program builds */ \
    X(Frame, double, buildSeconds, 0.0, "build_seconds", Seconds, Sum, Time, ", build {}", "build s") \
    /* how the program was obtained: "hit" (disk cache), "miss" (built and stored), "off" (built, \
       no disk cache), "driver" (built; the driver caches programs itself) or "memory" (built \
       earlier in this run) */ \
    X(Frame, std::string, programCache, {}, "program_cache", Name, Same, Time, " (program cache {})", "program") \
    X(Frame, double, uploadSeconds, 0.0, "upload_seconds", Seconds, Sum, Time, ", upload {}", "upload s") \
    X(Frame, double, kernelSeconds, 0.0, "kernel_seconds", Seconds, Sum, Time, ", kernels {}", "kernel s") \
    X(Frame, double, readSeconds, 0.0, "read_seconds", Seconds, Sum, Time, ", read {}", "read s") \
    /* wall time of the whole frame */ \
    X(Frame, double, renderSeconds, 0.0, "render_seconds", Seconds, Sum, Time, ", frame {}", "frame s") \
    /* seconds of host bricking and device kernels that overlapped (their sum past the wall */ \
    /* time of the frame) */ \
    X(Frame, double, overlapSeconds, 0.0, "overlap_seconds", Seconds, Sum, Time, " ({} of bricking and kernels overlapped)", "overlap s") \
    X(Outer, double, writeSeconds, 0.0, "write_seconds", Seconds, Sum, Time, ", write {}", "write s") \
    X(Outer, double, totalSeconds, 0.0, "total_seconds", Seconds, Sum, Time, ", total {}", "total s") \
    /* counted on the device */ \
    X(Frame, std::uint64_t, samples, 0, "samples", Count, Sum, Work, "{} samples", "samples") \
    /* bricks covering the active topology */ \
    X(Frame, std::uint64_t, bricksTotal, 0, "bricks_total", Count, Sum, Bricks, "{} total", "bricks") \
    /* bricks of the topology's bounding lattice box that cover no active topology */ \
    X(Frame, std::uint64_t, bricksCulledEmpty, 0, "bricks_culled_empty", Count, Sum, Bricks, " ({} empty left out)", "empty") \
    X(Frame, std::uint64_t, bricksCulledFrustum, 0, "bricks_culled_frustum", Count, Sum, Bricks, ", {} outside the view", "outside") \
    /* value range classifies as transparent */ \
    X(Frame, std::uint64_t, bricksCulledTransparent, 0, "bricks_culled_transparent", Count, Sum, Bricks, ", {} transparent", "transp") \
    /* every ray through the brick had stopped */ \
    X(Frame, std::uint64_t, bricksCulledOccluded, 0, "bricks_culled_occluded", Count, Sum, Bricks, ", {} occluded", "occluded") \
    X(Frame, std::uint64_t, bricksRendered, 0, "bricks_rendered", Count, Sum, Bricks, ", {} rendered", "rendered") \
    /* dense blocks copied out of the grid */ \
    X(Frame, std::uint64_t, bricksExtracted, 0, "bricks_extracted", Count, Sum, Pool, "{} extracted", "extracted") \
    /* rendered bricks whose voxels are all one value: read from a slot shared by that value \
       (filled on the device once), neither extracted nor uploaded */ \
    X(Frame, std::uint64_t, bricksConstant, 0, "bricks_constant", Count, Sum, Pool, ", {} constant", "constant") \
    /* bricks copied into the device pool */ \
    X(Frame, std::uint64_t, bricksUploaded, 0, "bricks_uploaded", Count, Sum, Pool, ", {} uploaded", "uploaded") \
    /* rendered from the pool without an upload */ \
    X(Frame, std::uint64_t, bricksReused, 0, "bricks_reused", Count, Sum, Pool, ", {} reused", "reused") \
    /* groups of bricks that fit the pool at once */ \
    X(Frame, std::uint64_t, batches, 0, "batches", Count, Sum, Pool, ", {} batches", "batches") \
    /* bricks the device pool holds */ \
    X(Frame, std::uint64_t, poolSlots, 0, "pool_slots", Count, Same, Pool, ", {} slots", "slots") \
    /* most pool bytes holding bricks at once */ \
    X(Frame, std::uint64_t, peakPoolBytes, 0, "peak_pool_bytes", Mib, Max, Pool, ", {} peak", "pool MiB") \
    X(Frame, std::uint64_t, deviceBudgetBytes, 0, "device_budget_bytes", Mib, Same, Pool, " of a {} device budget", "device MiB") \
    /* of the budget: frame buffers and work lists */ \
    X(Frame, std::uint64_t, deviceReserveBytes, 0, "device_reserve_bytes", Mib, Same, Pool, " ({} for frames and work lists)", "reserve MiB") \
    X(Frame, std::uint64_t, hostBudgetBytes, 0, "host_budget_bytes", MibOrNone, Same, Host, "budget {}", "host budget MiB") \
    /* most host bytes of voxels at once: the grid as loaded (OpenVDB's count) plus staging */ \
    X(Frame, std::uint64_t, peakHostBytes, 0, "peak_host_bytes", Mib, Max, Host, ", {} peak voxels and staging", "host MiB") \
    /* the process's peak resident set size so far */ \
    X(Frame, std::uint64_t, peakRssBytes, 0, "peak_rss_bytes", Mib, Max, Host, ", peak RSS {}", "RSS MiB") \
    /* times a delayed-loading grid dropped its loaded voxels */ \
    X(Frame, std::uint64_t, gridReleases, 0, "grid_releases", Count, Sum, Host, ", {} grid releases", "releases") \
    X(Frame, std::uint64_t, layers, 0, "layers", Count, Sum, Bricks, " in {} layers", "layers") \
    X(Frame, std::uint64_t, launches, 0, "launches", Count, Sum, Work, ", {} launches", "launches") \
    X(Frame, std::uint64_t, workGroups, 0, "work_groups", Count, Sum, Work, ", {} work-groups", "groups") \
    /* brick voxels copied to the device */ \
    X(Frame, std::uint64_t, bytesUploaded, 0, "bytes_uploaded", Mib, Sum, Work, ", {} of bricks uploaded", "uploaded MiB") \
    /* frame constants, transfer function, descriptors, work lists */ \
    X(Frame, std::uint64_t, controlBytesUploaded, 0, "control_bytes_uploaded", Bytes, Sum, Work, ", {} of control data", "control B") \
    /* counted on the device */ \
    X(Frame, std::uint64_t, globalVoxelReads, 0, "global_voxel_reads", Count, Sum, Reads, "{} global voxel reads", "global reads") \
    /* work-groups (a screen tile inside a brick) */ \
    X(Frame, std::uint64_t, tiles, 0, "tiles", Count, Sum, Reads, ", {} tiles", "tiles") \
    /* tiles the chosen path could not take */ \
    X(Frame, std::uint64_t, tilesFallback, 0, "tiles_fallback", Count, Sum, Reads, ", {} fallback", "fallbk") \
    /* tiles auto sent from march to direct: window wider than kMarchWindowPerRay a ray */ \
    X(Frame, std::uint64_t, tilesWideDirect, 0, "tiles_wide_direct", Count, Sum, Reads, ", {} wide to direct", "wide") \
    X(Frame, std::uint64_t, localBytesPerGroup, 0, "local_bytes_per_group", Bytes, Max, Reads, ", {} local a group", "local B") \
    /* "rows" or "elements" (device::MarchCopies) */ \
    X(Frame, std::string, marchCopies, {}, "march_copies", Name, Same, Reads, ", copies by {}", "copies") \
    /* rays a march work-item marches (device::marchRaysPerItem) */ \
    X(Frame, int, marchRaysPerItem, 1, "march_rays_per_item", Count, Same, Reads, ", rays a march item: {}", "rays") \
    /* dense voxels per core voxel, minus one */ \
    X(Frame, double, haloOverhead, 0.0, "halo_overhead", Fraction, Same, Work, ", halo overhead {}", "halo %")
// clang-format on

// A row's member, only in the struct of its owner.
#define MC_STAT_MEMBER_Frame(type, member, init) type member = init;
#define MC_STAT_MEMBER_Outer(type, member, init)
#define MC_STAT_FRAME_MEMBER(owner, type, member, init, ...) \
    MC_STAT_MEMBER_##owner(type, member, init)
#define MC_STAT_OUTER_MEMBER_Frame(type, member, init)
#define MC_STAT_OUTER_MEMBER_Outer(type, member, init) type member = init;
#define MC_STAT_OUTER_MEMBER(owner, type, member, init, ...) \
    MC_STAT_OUTER_MEMBER_##owner(type, member, init)

/// What the renderer measures in one frame (render::Renderer::render fills it).
struct RenderStats {
    MC_RENDER_STATS(MC_STAT_FRAME_MEMBER)
};

/// Phases measured outside the renderer (opening the file, writing the image).
struct OuterTimes {
    MC_RENDER_STATS(MC_STAT_OUTER_MEMBER)
};

/// Every statistic, by its member's name.
enum class Stat {
#define MC_STAT_ID(owner, type, member, ...) member,
    MC_RENDER_STATS(MC_STAT_ID)
#undef MC_STAT_ID
};

/// One row of the list, for code that walks it.
struct StatInfo {
    Stat id;
    StatOwner owner;
    const char* key;  ///< the JSON key
    StatUnit unit;
    StatMerge merge;
    StatLine line;
    const char* text;
    const char* header;
};

inline constexpr StatInfo kStats[] = {
#define MC_STAT_INFO(owner, type, member, init, key, unit, merge, line, text, header) \
    {Stat::member,     StatOwner::owner, key,  StatUnit::unit,                        \
     StatMerge::merge, StatLine::line,   text, header},
    MC_RENDER_STATS(MC_STAT_INFO)
#undef MC_STAT_INFO
};
inline constexpr std::size_t kStatCount = sizeof(kStats) / sizeof(kStats[0]);

constexpr const StatInfo& statInfo(Stat id) {
    return kStats[static_cast<std::size_t>(id)];
}

/// Calls `f(value)` with the statistic's value in `stats` or `outer`, whichever holds it.
template <typename F>
void visitStat(const RenderStats& stats, const OuterTimes& outer, Stat id, F&& f) {
#define MC_STAT_VISIT_Frame(member) \
    case Stat::member:              \
        f(stats.member);            \
        return;
#define MC_STAT_VISIT_Outer(member) \
    case Stat::member:              \
        f(outer.member);            \
        return;
#define MC_STAT_VISIT(owner, type, member, ...) MC_STAT_VISIT_##owner(member)
    switch (id) { MC_RENDER_STATS(MC_STAT_VISIT) }
#undef MC_STAT_VISIT
#undef MC_STAT_VISIT_Frame
#undef MC_STAT_VISIT_Outer
}

/// Adds one frame's statistics to `total` by each statistic's StatMerge (Same takes the
/// frame's value: it is the same for every frame).
void mergeStats(RenderStats& total, const RenderStats& frame);

/// A statistic's value as --stats shows it (with its unit), or as a table cell (`cell`: the
/// number alone, in the unit its header names).
std::string formatStat(const RenderStats& stats, const OuterTimes& outer, Stat id, bool cell);

std::string statsText(const RenderStats& stats, const OuterTimes& outer);
std::string statsJson(const RenderStats& stats, const OuterTimes& outer);

}  // namespace vdbmarch::render
