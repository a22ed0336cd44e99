#include "render/stats.h"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

namespace vdbmarch::render {

namespace {
nlohmann::ordered_json toJson(const RenderStats& s, const OuterTimes& o) {
    nlohmann::ordered_json j;
    j["device"] = s.device;
    j["path"] = s.path;
    j["path_source"] = s.pathSource;
    j["filter"] = s.filter;
    j["brick_size"] = s.brickSize;
    j["halo_lo"] = s.haloLo;
    j["halo_hi"] = s.haloHi;
    j["open_seconds"] = o.openSeconds;
    j["brick_seconds"] = s.brickSeconds;
    j["build_seconds"] = s.buildSeconds;
    j["program_cache"] = s.programCache;
    j["upload_seconds"] = s.uploadSeconds;
    j["kernel_seconds"] = s.kernelSeconds;
    j["read_seconds"] = s.readSeconds;
    j["render_seconds"] = s.renderSeconds;
    j["overlap_seconds"] = s.overlapSeconds;
    j["write_seconds"] = o.writeSeconds;
    j["total_seconds"] = o.totalSeconds;
    j["samples"] = s.samples;
    j["bricks_total"] = s.bricksTotal;
    j["bricks_culled_empty"] = s.bricksCulledEmpty;
    j["bricks_culled_frustum"] = s.bricksCulledFrustum;
    j["bricks_culled_transparent"] = s.bricksCulledTransparent;
    j["bricks_culled_occluded"] = s.bricksCulledOccluded;
    j["bricks_rendered"] = s.bricksRendered;
    j["bricks_extracted"] = s.bricksExtracted;
    j["bricks_constant"] = s.bricksConstant;
    j["bricks_uploaded"] = s.bricksUploaded;
    j["bricks_reused"] = s.bricksReused;
    j["batches"] = s.batches;
    j["pool_slots"] = s.poolSlots;
    j["peak_pool_bytes"] = s.peakPoolBytes;
    j["device_budget_bytes"] = s.deviceBudgetBytes;
    j["device_reserve_bytes"] = s.deviceReserveBytes;
    j["host_budget_bytes"] = s.hostBudgetBytes;
    j["peak_host_bytes"] = s.peakHostBytes;
    j["peak_rss_bytes"] = s.peakRssBytes;
    j["grid_releases"] = s.gridReleases;
    j["layers"] = s.layers;
    j["launches"] = s.launches;
    j["work_groups"] = s.workGroups;
    j["bytes_uploaded"] = s.bytesUploaded;
    j["control_bytes_uploaded"] = s.controlBytesUploaded;
    j["global_voxel_reads"] = s.globalVoxelReads;
    j["tiles"] = s.tiles;
    j["tiles_fallback"] = s.tilesFallback;
    j["tiles_wide_direct"] = s.tilesWideDirect;
    j["local_bytes_per_group"] = s.localBytesPerGroup;
    j["march_copies"] = s.marchCopies;
    j["march_rays_per_item"] = s.marchRaysPerItem;
    j["halo_overhead"] = s.haloOverhead;
    return j;
}
}  // namespace

std::string statsJson(const RenderStats& s, const OuterTimes& o) {
    return toJson(s, o).dump(2) + "\n";
}

std::string statsText(const RenderStats& s, const OuterTimes& o) {
    std::ostringstream out;
    char line[256];
    out << "device   " << s.device << "\n";
    const std::string source = s.pathSource == "option"  ? "--path"
                               : s.pathSource == "tuned" ? "auto: measured by tune --store"
                                                         : "auto: device rule";
    out << "path     " << s.path << " (" << source << "), filter " << s.filter << ", bricks "
        << s.brickSize << "^3 + halo " << s.haloLo << "/" << s.haloHi << "\n";
    std::snprintf(line, sizeof line,
                  "time     open %.3f s, bricks %.3f s, build %.3f s (program cache %s), upload "
                  "%.3f s, kernels "
                  "%.3f s, read %.3f s, write %.3f s, total %.3f s (%.3f s of bricking and "
                  "kernels overlapped)\n",
                  o.openSeconds, s.brickSeconds, s.buildSeconds, s.programCache.c_str(),
                  s.uploadSeconds, s.kernelSeconds, s.readSeconds, o.writeSeconds, o.totalSeconds,
                  s.overlapSeconds);
    out << line;
    out << "bricks   " << s.bricksTotal << " total (" << s.bricksCulledEmpty << " empty left out), "
        << s.bricksCulledFrustum << " outside the view, " << s.bricksCulledTransparent
        << " transparent, " << s.bricksCulledOccluded << " occluded, " << s.bricksRendered
        << " rendered in " << s.layers << " layers\n";
    const double mibf = 1048576.0;
    std::snprintf(line, sizeof line,
                  "pool     %llu slots (%.1f MiB peak of a %.1f MiB device budget), %llu batches, "
                  "%llu extracted, %llu uploaded, %llu reused, %llu constant\n",
                  static_cast<unsigned long long>(s.poolSlots), s.peakPoolBytes / mibf,
                  s.deviceBudgetBytes / mibf, static_cast<unsigned long long>(s.batches),
                  static_cast<unsigned long long>(s.bricksExtracted),
                  static_cast<unsigned long long>(s.bricksUploaded),
                  static_cast<unsigned long long>(s.bricksReused),
                  static_cast<unsigned long long>(s.bricksConstant));
    out << line;
    std::snprintf(line, sizeof line,
                  "host     %.1f MiB peak voxels and staging%s, peak RSS %.1f MiB, %llu grid "
                  "releases\n",
                  s.peakHostBytes / mibf,
                  s.hostBudgetBytes
                      ? (" (budget " + std::to_string(s.hostBudgetBytes >> 20) + " MiB)").c_str()
                      : "",
                  s.peakRssBytes / mibf, static_cast<unsigned long long>(s.gridReleases));
    out << line;
    std::snprintf(line, sizeof line,
                  "work     %llu samples, %llu work-groups, %.1f MiB of bricks uploaded, "
                  "halo overhead %.1f %%\n",
                  static_cast<unsigned long long>(s.samples),
                  static_cast<unsigned long long>(s.workGroups), s.bytesUploaded / 1048576.0,
                  100.0 * s.haloOverhead);
    out << line;
    std::snprintf(
        line, sizeof line,
        "reads    %llu global voxel reads (%.2f a sample), %llu tiles, %llu fallback, "
        "%llu wide to direct, %llu B local a group, copies by %s, rays a march item: %d\n",
        static_cast<unsigned long long>(s.globalVoxelReads),
        s.samples ? static_cast<double>(s.globalVoxelReads) / s.samples : 0.0,
        static_cast<unsigned long long>(s.tiles), static_cast<unsigned long long>(s.tilesFallback),
        static_cast<unsigned long long>(s.tilesWideDirect),
        static_cast<unsigned long long>(s.localBytesPerGroup), s.marchCopies.c_str(),
        s.marchRaysPerItem);
    out << line;
    return out.str();
}

}  // namespace vdbmarch::render
