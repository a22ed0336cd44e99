#include "render/renderer.h"

#include "base/clock.h"
#include "render/execute.h"
#include "render/reference_renderer.h"
#include "render/schedule.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sys/resource.h>

namespace vdbmarch::render {

io::Image renderReferenceFrame(const openvdb::FloatGrid& grid, const RenderSettings& s) {
    const FramePlan plan = planFrame(grid, s);
    return renderReference(grid, plan.geometry, plan.filters, plan.tf, plan.shading, plan.tauMax,
                           plan.mode);
}

namespace {

std::uint64_t peakRssBytes() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return static_cast<std::uint64_t>(usage.ru_maxrss) * 1024;  // Linux reports KiB
}

/// Bricks in a lattice box, saturating (sparse grids can span 2^27 bricks along an axis).
std::uint64_t latticeVolume(const openvdb::CoordBBox& box) {
    if (box.empty())
        return 0;
    const long double v = static_cast<long double>(box.dim().x()) * box.dim().y() * box.dim().z();
    return v >= 1.8e19L ? std::numeric_limits<std::uint64_t>::max() : static_cast<std::uint64_t>(v);
}

// What the device counted, and the frame's totals.
void finishStats(RenderStats& stats,
                 const device::Raycaster& raycaster,
                 const io::GridSource& source,
                 Clock::time_point frameStart) {
    const device::RaycastStats& r = raycaster.stats();
    stats.launches = r.launches;
    stats.workGroups = r.workGroups;
    stats.uploadSeconds = r.uploadSeconds;
    stats.kernelSeconds = r.kernelSeconds;
    stats.readSeconds = r.readSeconds;
    stats.bytesUploaded = r.brickBytesUploaded;
    stats.controlBytesUploaded = r.controlBytesUploaded;
    stats.localBytesPerGroup = r.localBytesPerGroup;
    stats.samples = raycaster.samples();
    stats.globalVoxelReads = raycaster.globalVoxelReads();
    if (!source.delayed())
        stats.peakHostBytes = std::max(stats.peakHostBytes, source.baseBytes());
    stats.peakRssBytes = peakRssBytes();
    stats.renderSeconds = secondsSince(frameStart);
    // Host work (bricking, enqueueing copies) and device work (kernels) that ran at the same
    // time: their sum beyond the frame's wall time.
    stats.overlapSeconds =
        std::max(0.0, stats.brickSeconds + stats.uploadSeconds + stats.kernelSeconds +
                          stats.readSeconds + stats.buildSeconds - stats.renderSeconds);
}

// The frame's settings, in the image's header attributes.
void addFrameAttributes(io::Image& image,
                        const FramePlan& plan,
                        const RenderSettings& s,
                        const RenderStats& stats) {
    addModeAttributes(image, plan.mode);
    image.attributes["vdbmarch:filter"] = stats.filter;
    image.attributes["vdbmarch:path"] = stats.path;
    image.attributes["vdbmarch:step"] = std::to_string(s.step);
    image.attributes["vdbmarch:brick"] = std::to_string(s.brickSize);
    image.attributes["vdbmarch:transfer"] = plan.tf.name;
    image.attributes["vdbmarch:camera"] = plan.camera.asOptions();
}

}  // namespace

struct Renderer::State {
    State(device::Context& context, device::ProgramCache& programs)
        : raycaster(context, programs) {}
    device::Raycaster raycaster;
    Residency residency;
    std::optional<std::pair<double, double>> streamedRange;  // of a delayed-loading source
};

Renderer::Renderer(device::Context& context, device::ProgramCache& programs)
    : mContext(context), mPrograms(programs), mState(std::make_unique<State>(context, programs)) {}

Renderer::~Renderer() = default;

io::Image renderFrame(const openvdb::FloatGrid& grid,
                      const RenderSettings& s,
                      device::Context& context,
                      device::ProgramCache& programs,
                      RenderStats& stats) {
    io::GridSource source = io::GridSource::borrow(grid);
    Renderer renderer(context, programs);
    return renderer.render(source, s, stats);
}

io::Image Renderer::render(io::GridSource& source,
                           const RenderSettings& settings,
                           RenderStats& stats,
                           const ProgressCallback& progress,
                           FrameAccumulators* accumulators) {
    const auto frameStart = Clock::now();
    State& st = *mState;
    const device::DeviceInfo& info = mContext.info();
    // Plan: the settings validated and resolved against the grid.
    validateSettings(settings);
    if (st.residency.sourceId != source.identity())
        st.streamedRange.reset();
    const RenderSettings s = settingsForSource(settings, source, st.streamedRange);
    const FramePlan plan = planCheckedFrame(source.grid(), s);
    const PathChoice path = choosePath(s, info, plan.filters);
    stats = RenderStats{};
    stats.device = info.name;
    stats.path = device::pathName(path.path);
    stats.pathSource = path.source;
    stats.filter = filters::filterInfo(s.filter).name;
    stats.brickSize = s.brickSize;
    stats.haloLo = plan.filters.lo;
    stats.haloHi = plan.filters.hi;

    // Schedule: the bricks in view, front to back, and the budgets they stream through.
    const auto coverStart = Clock::now();
    const openvdb::math::Transform xform = source.grid().transform();
    const brick::BrickLayout layout =
        brick::anchoredLayout(source.grid(), s.brickSize, plan.filters.lo, plan.filters.hi);
    brick::BrickSet topology = brick::coverActiveTopology(source.grid(), layout);
    if (s.brickDomain)
        s.brickDomain(topology, plan);
    const BrickSelection bricks =
        selectBricks(std::move(topology), xform, plan.camera, plan.geometry);
    stats.bricksTotal = bricks.set.keys.size();
    stats.bricksCulledEmpty = latticeVolume(bricks.set.keyBounds) - bricks.set.keys.size();
    stats.bricksCulledFrustum = bricks.set.keys.size() - bricks.visible.size();
    stats.haloOverhead = static_cast<double>(layout.voxels()) /
                             (static_cast<double>(layout.size) * layout.size * layout.size) -
                         1.0;
    double brickSeconds = secondsSince(coverStart);
    const FrameGeometry& g = plan.geometry;
    // A frame with no frame before it on this pool and none after it: its bricks only stream
    // through (a turntable's last frame keeps the pool size of the frames before it).
    const bool streamOnly = !s.keepBricks && st.raycaster.poolSlots() == 0;
    const DeviceBudget device =
        planDeviceBudget(s.deviceMemory, info, g.width, g.height, s.tile, plan.tf.table.size(),
                         layout, stats.bricksTotal, availableHostMemory(), streamOnly);
    stats.deviceBudgetBytes = device.budgetBytes;
    stats.deviceReserveBytes = device.frameBytes + device.workReserveBytes;
    stats.poolSlots = device.poolSlots;
    const std::uint64_t leafBytes = source.delayed() ? leafBytesPerBrick(layout) : 0;
    const std::size_t hostBatch =
        std::min(hostBatchBricks(s.hostMemory, source.baseBytes(), source.delayed(),
                                 device.slotBytes, leafBytes),
                 stagingBatchBricks(info, device));
    stats.hostBudgetBytes = s.hostMemory;
    const device::MarchCopies copies = s.marchCopies.value_or(device::defaultMarchCopies(info));
    stats.marchCopies = device::marchCopiesName(copies);
    stats.marchRaysPerItem = device::marchRaysPerItem(copies);
    const McFrame frame = deviceFrame(plan, s.tile, layout.dim());
    const FrameSchedule schedule{
        bricks, plan.camera, xform, g, device, s.hostMemory, hostBatch, leafBytes,
        // Only dvr skips transparent bricks: mip and iso read every sample's value.
        BrickCulling(plan.tf, plan.filters, s.cullTransparent && plan.mode.mode == RenderMode::Dvr),
        // Stopped rays take no further samples (mip's never stop).
        s.cullOccluded && std::isfinite(frame.tauMax),
        tileRouting(path, info, s.localMemoryLimit, plan.filters, s.tile, layout),
        s.constantBricks};

    // Execute on the device. The program is obtained on another thread while the pool is made
    // and the first bricks are extracted: the first launch waits for it. (Started only now,
    // once the settings and budgets have passed their checks: a rejected frame does not wait
    // for a build.)
    device::Raycaster& raycaster = st.raycaster;
    const double buildBefore = mPrograms.buildSeconds();
    raycaster.setProgram(plan.filters.programOptions(), plan.filters.marchSlices(),
                         stats.marchRaysPerItem, copies, plan.filters.gpuRegisterCap());
    st.residency.prepare(source, layout, device.poolSlots, raycaster);
    raycaster.setControlBudget(device.workReserveBytes);
    raycaster.beginFrame(frame, plan.tf.table);
    executeFrame(schedule, source, st.residency, raycaster, stats, brickSeconds, progress,
                 frameStart);
    raycaster.awaitProgram();
    stats.buildSeconds = mPrograms.buildSeconds() - buildBefore;
    stats.programCache = device::programSourceName(mPrograms.lastSource());
    std::vector<float> aux;
    // Released before the read-back, not after: the device frees it once the kernels are done.
    if (!s.keepBricks)
        raycaster.releasePool();
    std::vector<float> accum = raycaster.finish(&aux);
    stats.brickSeconds = brickSeconds;
    finishStats(stats, raycaster, source, frameStart);
    io::Image image;
    if (accumulators) {
        // The caller composites them into the image: this one carries the attributes alone.
        accumulators->acc = std::move(accum);
        accumulators->aux = std::move(aux);
    } else {
        // The image takes over the accumulators' storage.
        image = imageFromAccumulators(std::move(accum), aux, plan.geometry.width,
                                      plan.geometry.height, plan.mode);
    }
    addFrameAttributes(image, plan, s, stats);
    return image;
}

}  // namespace vdbmarch::render
