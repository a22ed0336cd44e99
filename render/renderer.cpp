#include "render/renderer.h"

#include "brick/brick.h"
#include "brick/order.h"
#include "io/errors.h"
#include "render/frame.h"
#include "render/reference_renderer.h"

#include <openvdb/tools/Count.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>

namespace vdbmarch::render {

namespace {
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}
}  // namespace

TransferFunction resolveTransferFunction(const RenderSettings& s, const openvdb::FloatGrid& grid) {
    // A path that exists is a file; anything else must be a preset name.
    std::error_code ec;
    if (std::filesystem::is_regular_file(s.transfer, ec)) {
        return loadTransferFunction(s.transfer, s.tfRange, s.densityScale);
    }
    double lo, hi;
    if (s.tfRange) {
        lo = s.tfRange->first;
        hi = s.tfRange->second;
    } else {
        lo = 0.0;
        hi = 1.0;
        if (grid.activeVoxelCount() > 0 || grid.tree().activeTileCount() > 0) {
            const openvdb::math::MinMax<float> mm = openvdb::tools::minMax(grid.tree());
            lo = std::min(0.0, static_cast<double>(mm.min()));
            hi = static_cast<double>(mm.max());
            if (!std::isfinite(lo))
                lo = 0.0;
            if (!std::isfinite(hi) || !(hi > lo))
                hi = lo + 1.0;
        }
    }
    return makeTransferPreset(s.transfer, lo, hi, s.densityScale);
}

namespace {
McShading makeShading(const RenderSettings& s,
                      const Camera& camera,
                      const FrameGeometry& g,
                      const TransferFunction& tf) {
    McShading sh{};
    // Normals: the inverse transpose of the index-to-world matrix maps index-space gradients.
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c)
            sh.gradToWorld[4 * r + c] = static_cast<float>(g.worldToIndex[c][r]);
    }
    openvdb::Vec3d light =
        s.light ? *s.light : -0.4 * camera.right + 0.6 * camera.upAxis + 1.0 * camera.back;
    if (!(light.length() > 0.0) || !std::isfinite(light.length())) {
        MC_THROW(InputError, "--light ", light, " is not a direction");
    }
    light.normalize();
    for (int a = 0; a < 3; ++a)
        sh.light[a] = static_cast<float>(light[a]);
    sh.light[3] = 1.0f;
    sh.ka = static_cast<float>(s.ambient);
    sh.kd = static_cast<float>(s.diffuse);
    sh.ks = static_cast<float>(s.specular);
    sh.shininess = static_cast<float>(s.shininess);
    sh.minGradient = static_cast<float>(1e-4 * (tf.hi - tf.lo));
    sh.aoStrength = static_cast<float>(s.aoStrength);
    const double sigmaR = s.bilateralSigma * (tf.hi - tf.lo);
    sh.bilateralRangeK = static_cast<float>(1.0 / (2.0 * sigmaR * sigmaR));
    return sh;
}
}  // namespace

device::Path autoPath(const device::DeviceInfo& info) {
    // On-chip local memory is what the explicit cache is for; where local memory is ordinary
    // RAM (CPU devices) the lock-step march without the cache is faster (docs/BENCHMARKS.md).
    return info.localMemoryOnChip ? device::Path::March : device::Path::Lockstep;
}

FramePlan planFrame(const openvdb::FloatGrid& grid, const RenderSettings& s) {
    validateSettings(s);
    FramePlan plan;
    plan.tf = resolveTransferFunction(s, grid);
    plan.mode = planMode(grid, s.mode, s.isovalue, s.shader, s.depthOpacity, plan.tf.lo, plan.tf.hi,
                         plan.tf.maxSigma(plan.tf.lo, plan.tf.hi));
    // Surfaces are shaded with the gradient of the filter in use (central differences for the
    // filters without one).
    const bool iso = plan.mode.mode == RenderMode::Iso;
    plan.filters = filters::configureFilters(s.filter, iso ? filters::Shading::Phong : s.shading,
                                             s.ao, s.aoRadius);
    const openvdb::math::Transform& xform = grid.transform();
    const openvdb::CoordBBox active = grid.evalActiveVoxelBoundingBox();
    plan.camera = resolveCamera(s.camera, worldBounds(xform, active));
    plan.geometry = makeFrameGeometry(plan.camera, xform, frameOrigin(active), s.step);
    plan.shading = makeShading(s, plan.camera, plan.geometry, plan.tf);
    setSurfaceShading(plan.shading, s.shader, xform, plan.geometry.origin,
                      worldBounds(xform, active));
    plan.tauMax = s.cutoff > 0.0 ? -std::log(s.cutoff) : std::numeric_limits<double>::infinity();
    return plan;
}

io::Image renderReferenceFrame(const openvdb::FloatGrid& grid, const RenderSettings& s) {
    const FramePlan plan = planFrame(grid, s);
    return renderReference(grid, plan.geometry, plan.filters, plan.tf, plan.shading, plan.tauMax,
                           plan.mode);
}

void validateSettings(const RenderSettings& s) {
    if (s.tile < 1 || MC_AXIS_BLOCK % s.tile != 0) {
        MC_THROW(InputError, "--tile ", s.tile, " must divide ", MC_AXIS_BLOCK,
                 " (accepted: 1, 2, 4, 8, 16)");
    }
    if (!(s.cutoff >= 0.0 && s.cutoff < 1.0)) {
        MC_THROW(InputError, "--cutoff ", s.cutoff, " must lie in [0, 1)");
    }
    if (!(s.step > 0.0) || !std::isfinite(s.step)) {
        MC_THROW(InputError, "--step ", s.step, " must be a positive number of voxels");
    }
    if (!(s.densityScale >= 0.0) || !std::isfinite(s.densityScale)) {
        MC_THROW(InputError, "--density-scale ", s.densityScale, " must be zero or positive");
    }
    if (!(s.depthOpacity > 0.0 && s.depthOpacity < 1.0)) {
        MC_THROW(InputError, "--depth-opacity ", s.depthOpacity, " must lie in (0, 1)");
    }
    if (s.isovalue && !std::isfinite(*s.isovalue)) {
        MC_THROW(InputError, "--isovalue ", *s.isovalue, " must be a finite value");
    }
    brick::validateLayout(brick::BrickLayout{s.brickSize, 0, 0});
    for (const auto& [name, v] : {std::pair<const char*, double>{"ao-strength", s.aoStrength},
                                  {"ambient", s.ambient},
                                  {"diffuse", s.diffuse},
                                  {"specular", s.specular},
                                  {"shininess", s.shininess}}) {
        if (!(v >= 0.0) || !std::isfinite(v)) {
            MC_THROW(InputError, "--", name, " ", v, " must be zero or positive");
        }
    }
    if (!(s.bilateralSigma > 0.0) || !std::isfinite(s.bilateralSigma)) {
        MC_THROW(InputError, "--bilateral-sigma ", s.bilateralSigma, " must be positive");
    }
    if (s.aoRadius < 1 || s.aoRadius > filters::kMaxOcclusionRadius) {
        MC_THROW(InputError, "--ao-radius ", s.aoRadius, " is out of range (1 to ",
                 filters::kMaxOcclusionRadius, " voxels)");
    }
    // Camera options are checked against a unit box: the volume does not change their validity.
    resolveCamera(s.camera, openvdb::BBoxd(openvdb::Vec3d(0.0), openvdb::Vec3d(1.0)));
}

io::Image renderFrame(const openvdb::FloatGrid& grid,
                      const RenderSettings& s,
                      device::Context& context,
                      device::ProgramCache& programs,
                      RenderStats& stats) {
    const auto frameStart = Clock::now();
    const filters::FilterInfo& filter = filters::filterInfo(s.filter);
    const FramePlan plan = planFrame(grid, s);
    const filters::FilterConfig& config = plan.filters;
    const TransferFunction& tf = plan.tf;
    const Camera& camera = plan.camera;
    const FrameGeometry& geometry = plan.geometry;
    const openvdb::math::Transform& xform = grid.transform();

    stats = RenderStats{};
    stats.device = context.info().name;
    const device::Path path = s.path ? *s.path : autoPath(context.info());
    stats.path = device::pathName(path);
    stats.filter = filter.name;
    stats.brickSize = s.brickSize;
    stats.haloLo = config.lo;
    stats.haloHi = config.hi;

    // Bricks: cover the topology, drop those outside the view, extract the rest.
    const auto brickStart = Clock::now();
    brick::BrickLayout layout{s.brickSize, config.lo, config.hi};
    const brick::BrickSet set = brick::coverActiveTopology(grid, layout);
    stats.bricksTotal = set.keys.size();
    std::vector<std::uint32_t> visible;
    std::vector<PixelRect> rects;
    for (std::uint32_t i = 0; i < set.keys.size(); ++i) {
        const openvdb::Vec3d lo = layout.coreOrigin(set.keys[i]).asVec3d();
        const PixelRect r =
            projectBox(camera, xform, openvdb::BBoxd(lo, lo + openvdb::Vec3d(layout.size)));
        if (r.empty())
            continue;
        visible.push_back(i);
        rects.push_back(r);
    }
    stats.bricksCulledFrustum = set.keys.size() - visible.size();
    std::vector<float> voxels(visible.size() * layout.voxels());
    const std::vector<brick::BrickRange> ranges =
        brick::extractBricks(grid, set, visible, voxels.data());

    // Bricks whose values all classify as transparent contribute nothing: drop them. The
    // range a filter can reconstruct from a brick's taps is its value range, widened by the
    // filter's overshoot (cubic interpolation leaves the data range).
    const double overshoot = filters::overshootBound(config.value);
    std::size_t kept = 0;
    for (std::size_t i = 0; i < visible.size(); ++i) {
        const brick::BrickRange& r = ranges[i];
        const double span = static_cast<double>(r.max) - r.min;
        // Only dvr skips them: mip and iso read every sample's value.
        const bool transparent =
            s.cullTransparent && plan.mode.mode == RenderMode::Dvr && !r.nonFinite &&
            std::isfinite(span) &&
            tf.maxSigma(r.min - overshoot * span, r.max + overshoot * span) <= 0.0;
        if (transparent) {
            ++stats.bricksCulledTransparent;
            continue;
        }
        if (kept != i) {
            std::copy_n(voxels.begin() + i * layout.voxels(), layout.voxels(),
                        voxels.begin() + kept * layout.voxels());
            visible[kept] = visible[i];
            rects[kept] = rects[i];
        }
        ++kept;
    }
    visible.resize(kept);
    rects.resize(kept);
    voxels.resize(kept * layout.voxels());
    stats.bricksRendered = visible.size();
    stats.haloOverhead = static_cast<double>(layout.voxels()) /
                             (static_cast<double>(layout.size) * layout.size * layout.size) -
                         1.0;

    // Front-to-back layers over the visible bricks.
    brick::BrickSet visibleSet;
    visibleSet.layout = layout;
    for (std::uint32_t i : visible) {
        visibleSet.keys.push_back(set.keys[i]);
        visibleSet.keyBounds.expand(set.keys[i]);
    }
    const brick::Layers layers = geometry.orthographic
                                     ? brick::layersAlongDirection(visibleSet, geometry.viewIndex)
                                     : brick::layersFromEye(visibleSet, geometry.eyeIndex);
    stats.brickSeconds = secondsSince(brickStart);

    // Device: program, frame constants, bricks, one launch per layer.
    device::Raycaster raycaster(context, programs);
    const double buildBefore = programs.buildSeconds();
    raycaster.setProgram(config.programOptions(), config.taps());
    stats.buildSeconds = programs.buildSeconds() - buildBefore;

    McFrame frame = toDeviceFrame(geometry, s.tile, static_cast<float>(plan.tauMax));
    frame.tfLo = static_cast<float>(tf.lo);
    frame.tfScale = static_cast<float>(1.0 / (tf.hi - tf.lo));
    frame.tfSize = tf.size();
    frame.brickSize = layout.size;
    frame.brickDim = layout.dim();
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            frame.indexToWorld[4 * r + c] = static_cast<float>(geometry.indexToWorld[r][c]);
        }
    }
    frame.shading = plan.shading;
    setDeviceMode(frame, plan.mode);
    raycaster.beginFrame(frame, tf.table);

    std::vector<McBrick> descs(visible.size());
    for (std::size_t i = 0; i < visible.size(); ++i) {
        const openvdb::Coord lo = layout.coreOrigin(visibleSet.keys[i]) - geometry.origin;
        descs[i] = McBrick{{lo.x(), lo.y(), lo.z(), 0}, static_cast<mc_u32>(i), 0, 0, 0};
    }
    raycaster.setBricks(descs, voxels.data(), visible.size(), layout.voxels());

    // Local memory a march group may use: the ring, within the device's local memory (less a
    // little for the kernel's own __local arrays). A window side is capped so that any
    // combination of sides fits.
    std::uint64_t localBudget =
        context.info().localMemoryBytes > 1024 ? context.info().localMemoryBytes - 512 : 0;
    if (s.localMemoryLimit > 0)
        localBudget = std::min(localBudget, s.localMemoryLimit);
    const int sideCap = static_cast<int>(
        std::sqrt(static_cast<double>(localBudget) / (sizeof(float) * config.taps())));
    std::vector<McWork> direct, lockstep;
    std::map<std::pair<int, int>, std::vector<McWork>> march;  // by rounded window size
    for (const auto& layer : layers) {
        direct.clear();
        lockstep.clear();
        march.clear();
        for (std::uint32_t b : layer) {
            const PixelRect& r = rects[b];
            const openvdb::Coord coreMin(descs[b].coreMin[0], descs[b].coreMin[1],
                                         descs[b].coreMin[2]);
            for (int ty = (r.y0 / s.tile) * s.tile; ty < r.y1; ty += s.tile) {
                for (int tx = (r.x0 / s.tile) * s.tile; tx < r.x1; tx += s.tile) {
                    const int axis = geometry.axisAt(tx, ty);
                    ++stats.tiles;
                    if (path == device::Path::Direct) {
                        direct.push_back(McWork{b, tx, ty, mc_work_march(axis, 1)});
                        continue;
                    }
                    const int dir = tileDirection(geometry, tx, ty, s.tile, axis);
                    if (dir == 0) {  // rays of the tile run both ways: one ray per work-item
                        ++stats.tilesFallback;
                        direct.push_back(McWork{b, tx, ty, mc_work_march(axis, 1)});
                        continue;
                    }
                    const McWork item{b, tx, ty, mc_work_march(axis, dir)};
                    if (path == device::Path::Lockstep) {
                        lockstep.push_back(item);
                        continue;
                    }
                    const MarchWindow w = marchWindow(geometry, tx, ty, s.tile, axis, coreMin,
                                                      layout.size, config.lo, config.hi);
                    if (w.fast > sideCap || w.slow > sideCap) {  // footprint too large
                        ++stats.tilesFallback;
                        lockstep.push_back(item);
                        continue;
                    }
                    // Launches share one window size: round up to limit their number.
                    auto round8 = [&](int v) { return std::min((v + 7) / 8 * 8, sideCap); };
                    march[{round8(w.fast), round8(w.slow)}].push_back(item);
                }
            }
        }
        raycaster.launch(device::Path::Direct, direct);
        raycaster.launch(device::Path::Lockstep, lockstep);
        for (const auto& [size, items] : march) {
            raycaster.launch(device::Path::March, items, size.first, size.second);
        }
    }
    std::vector<float> aux;
    const std::vector<float> accum = raycaster.finish(&aux);
    stats.layers = layers.size();
    stats.launches = raycaster.stats().launches;
    stats.workGroups = raycaster.stats().workGroups;
    stats.uploadSeconds = raycaster.stats().uploadSeconds;
    stats.kernelSeconds = raycaster.stats().kernelSeconds;
    stats.readSeconds = raycaster.stats().readSeconds;
    stats.bytesUploaded = raycaster.stats().bytesUploaded;
    stats.samples = raycaster.samples();
    stats.globalVoxelReads = raycaster.globalVoxelReads();
    stats.localBytesPerGroup = raycaster.stats().localBytesPerGroup;

    io::Image image = imageFromAccumulators(accum, aux, geometry.width, geometry.height, plan.mode);
    addModeAttributes(image, plan.mode);
    image.attributes["vdbmarch:filter"] = filter.name;
    image.attributes["vdbmarch:path"] = stats.path;
    image.attributes["vdbmarch:step"] = std::to_string(s.step);
    image.attributes["vdbmarch:brick"] = std::to_string(s.brickSize);
    image.attributes["vdbmarch:transfer"] = tf.name;
    image.attributes["vdbmarch:camera"] = camera.asOptions();
    stats.renderSeconds = secondsSince(frameStart);
    return image;
}

}  // namespace vdbmarch::render
