#include "render/renderer.h"

#include "brick/brick.h"
#include "brick/order.h"
#include "brick/slot_cache.h"
#include "filters/voxel_policy.h"
#include "io/errors.h"
#include "render/frame.h"
#include "render/reference_renderer.h"
#include "render/tuned_paths.h"

#include <openvdb/tools/Count.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <sys/resource.h>
#include <tuple>
#include <utility>

namespace vdbmarch::render {

namespace {
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}
}  // namespace

namespace {
/// A preset's value range from the grid's: [min(0, min), max], made finite and non-empty.
std::pair<double, double> presetRange(double min, double max) {
    double lo = std::min(0.0, min), hi = max;
    if (!std::isfinite(lo))
        lo = 0.0;
    if (!std::isfinite(hi) || !(hi > lo))
        hi = lo + 1.0;
    return {lo, hi};
}

// Range of the active values as the voxel policy maps them (filters/voxel_policy.h), ignoring
// NaN and infinities: a single Inf voxel must not stretch the preset over [0, limit] and make
// the rest of the grid transparent (+Inf classifies like the top of the range instead).
openvdb::math::MinMax<float> activeValueRange(const openvdb::FloatGrid& grid) {
    const openvdb::math::MinMax<float> mm = openvdb::tools::minMax(grid.tree());
    if (!filters::needsSanitizing(mm.min()) && !filters::needsSanitizing(mm.max()))
        return mm;  // the common case: nothing for the policy to change
    openvdb::math::MinMax<float> out;
    for (auto it = grid.tree().cbeginValueOn(); it; ++it) {
        const float v = *it;
        if (std::isfinite(v))
            out.add(filters::sanitizeVoxel(v, 0.0f));
    }
    return out;
}
}  // namespace

TransferFunction resolveTransferFunction(const RenderSettings& s, const openvdb::FloatGrid& grid) {
    // A path that exists is a file; anything else must be a preset name.
    std::error_code ec;
    if (std::filesystem::is_regular_file(s.transfer, ec)) {
        return loadTransferFunction(s.transfer, s.tfRange, s.densityScale);
    }
    double lo = 0.0, hi = 1.0;
    if (s.tfRange) {
        lo = s.tfRange->first;
        hi = s.tfRange->second;
    } else if (grid.activeVoxelCount() > 0 || grid.tree().activeTileCount() > 0) {
        const openvdb::math::MinMax<float> mm = activeValueRange(grid);
        std::tie(lo, hi) = presetRange(mm.min(), mm.max());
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

device::Path autoPath() {
    // On-chip local memory is what the explicit cache is for. Where local memory is ordinary
    // RAM (CPU devices) the cache pays too, because a march group computes part of every sample
    // once for its tile, whatever the filters: the plane sums of a separable value, of the
    // gradient and of the occlusion's extinctions, and the bilateral value of each voxel
    // (device/kernels/raycast.cl; measured against direct in docs/BENCHMARKS.md). Where local
    // memory is RAM, tiles whose window is wide next to their rays still go to direct
    // (kMarchWindowPerRay), and a device that measures otherwise has `vdbmarch tune --store`.
    return device::Path::March;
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
    if (!(s.step >= kMinStep && s.step <= kMaxStep)) {
        MC_THROW(InputError, "--step ", s.step,
                 " is out of range: accepted are positive steps from ", kMinStep, " to ", kMaxStep,
                 " voxels");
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

namespace {

std::uint64_t peakRssBytes() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return static_cast<std::uint64_t>(usage.ru_maxrss) * 1024;  // Linux reports KiB
}

std::string mib(std::uint64_t bytes) {
    std::ostringstream s;
    s.precision(bytes < (10u << 20) ? 2 : 0);
    s << std::fixed << static_cast<double>(bytes) / (1 << 20) << " MiB";
    return s.str();
}

/// Upper bound of the leaf bytes one brick's extraction loads from a delayed-loading grid:
/// every leaf node its dense block can touch.
std::uint64_t leafBytesPerBrick(const brick::BrickLayout& layout) {
    // An interval of n voxels overlaps at most (n - 2) / 8 + 2 leaves of 8 along an axis.
    const std::uint64_t leaves = static_cast<std::uint64_t>(layout.dim() - 2) / 8 + 2;
    return leaves * leaves * leaves *
           (sizeof(openvdb::FloatTree::LeafNodeType) +
            openvdb::FloatTree::LeafNodeType::SIZE * sizeof(float));
}

/// Bricks in a lattice box, saturating (sparse grids can span 2^27 bricks along an axis).
std::uint64_t latticeVolume(const openvdb::CoordBBox& box) {
    if (box.empty())
        return 0;
    const long double v = static_cast<long double>(box.dim().x()) * box.dim().y() * box.dim().z();
    return v >= 1.8e19L ? std::numeric_limits<std::uint64_t>::max() : static_cast<std::uint64_t>(v);
}

bool sameLayout(const brick::BrickLayout& a, const brick::BrickLayout& b) {
    return a.size == b.size && a.lo == b.lo && a.hi == b.hi && a.origin == b.origin;
}

bool isTransferFile(const std::string& transfer) {
    std::error_code ec;
    return std::filesystem::is_regular_file(transfer, ec);
}

}  // namespace

std::optional<std::pair<double, double>> streamedValueRange(io::GridSource& source,
                                                            std::uint64_t hostBytes) {
    using Leaf = openvdb::FloatTree::LeafNodeType;
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    bool any = false;
    // The policy of activeValueRange: finite values only, as the voxel policy maps them.
    auto take = [&](float v) {
        if (!std::isfinite(v))
            return;
        v = filters::sanitizeVoxel(v, 0.0f);
        lo = std::min(lo, v);
        hi = std::max(hi, v);
        any = true;
    };
    // Active tiles live in the topology: no voxels loaded. The iterator stops above the leaves.
    auto tiles = source.grid().tree().cbeginValueOn();
    tiles.setMaxDepth(openvdb::FloatTree::ValueOnCIter::LEAF_DEPTH - 1);
    for (; tiles; ++tiles)
        take(*tiles);
    // Leaves in pieces that fit what the budget leaves beside the topology.
    const std::uint64_t leafBytes = sizeof(Leaf) + Leaf::SIZE * sizeof(float);
    const std::uint64_t base = source.baseBytes();
    const std::size_t piece = hostBytes > base + leafBytes
                                  ? static_cast<std::size_t>((hostBytes - base) / leafBytes)
                                  : std::numeric_limits<std::size_t>::max();
    std::size_t done = 0;
    while (true) {
        std::vector<const Leaf*> leaves;
        source.grid().tree().getNodes(leaves);
        if (done >= leaves.size())
            break;
        const std::size_t end = std::min(leaves.size(), done + piece);
        using Range = std::pair<float, float>;
        const Range r = tbb::parallel_reduce(
            tbb::blocked_range<std::size_t>(done, end),
            Range{std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity()},
            [&](const tbb::blocked_range<std::size_t>& rr, Range acc) {
                for (std::size_t i = rr.begin(); i != rr.end(); ++i) {
                    for (auto v = leaves[i]->cbeginValueOn(); v; ++v) {
                        const float x = filters::sanitizeVoxel(*v, 0.0f);
                        if (!std::isfinite(*v))
                            continue;
                        acc.first = std::min(acc.first, x);
                        acc.second = std::max(acc.second, x);
                    }
                }
                return acc;
            },
            [](Range a, const Range& b) {
                return Range{std::min(a.first, b.first), std::max(a.second, b.second)};
            });
        if (r.first <= r.second) {
            take(r.first);
            take(r.second);
        }
        done = end;
        if (hostBytes > 0 && done < leaves.size()) {
            leaves.clear();
            source.releaseVoxels();
        }
    }
    if (!any)
        return std::nullopt;
    return std::pair<double, double>{lo, hi};
}

std::uint64_t frameReserveBytes(int width, int height, int tile, std::size_t tfFloats) {
    const auto tiles = static_cast<std::uint64_t>((width + tile - 1) / tile) *
                       static_cast<std::uint64_t>((height + tile - 1) / tile);
    const std::uint64_t workLists = std::max<std::uint64_t>(64 << 10, 2 * tiles * sizeof(McWork));
    return device::frameDeviceBytes(width, height, tile, tfFloats) + workLists;
}

struct Renderer::State {
    State(device::Context& context, device::ProgramCache& programs)
        : raycaster(context, programs) {}
    device::Raycaster raycaster;
    brick::SlotCache slots;
    // What the resident bricks and cached ranges belong to.
    std::uint64_t sourceId = 0;
    brick::BrickLayout layout{0, 0, 0};
    // The value range of every brick extracted, with its cell ranges moved out: those are kept
    // only for the bricks in the pool (`slotCells`, by slot), so that what is remembered of a
    // volume far larger than the pool stays small a brick.
    std::map<openvdb::Coord, brick::BrickRange> ranges;
    std::vector<brick::CellRanges> slotCells;
    std::optional<std::pair<double, double>> streamedRange;  // of a delayed-loading source
};

Renderer::Renderer(device::Context& context, device::ProgramCache& programs)
    : mContext(context), mPrograms(programs), mState(std::make_unique<State>(context, programs)) {}

Renderer::~Renderer() = default;

std::vector<std::string> settingsWarnings(const RenderSettings& s) {
    std::vector<std::string> out;
    if (s.step > kLargeStep) {
        std::ostringstream m;
        m << "--step " << s.step << " is longer than " << kLargeStep
          << " voxels: features thinner than a step can be missed";
        out.push_back(m.str());
    }
    return out;
}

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
                           const ProgressCallback& progress) {
    const auto frameStart = Clock::now();
    State& st = *mState;
    RenderSettings s = settings;
    validateSettings(s);
    if (st.sourceId != source.identity())
        st.streamedRange.reset();
    // A preset over a delayed-loading grid: its value range read in pieces within the budget
    // (reading it whole would load every voxel).
    if (source.delayed() && !s.tfRange && !isTransferFile(s.transfer)) {
        if (!st.streamedRange) {
            const auto range = streamedValueRange(source, s.hostMemory);
            st.streamedRange = range ? presetRange(range->first, range->second)
                                     : std::pair<double, double>{0.0, 1.0};
        }
        s.tfRange = st.streamedRange;
    }

    const filters::FilterInfo& filter = filters::filterInfo(s.filter);
    const FramePlan plan = planFrame(source.grid(), s);
    const filters::FilterConfig& config = plan.filters;
    const TransferFunction& tf = plan.tf;
    const Camera& camera = plan.camera;
    const FrameGeometry& geometry = plan.geometry;
    // A copy: a delayed-loading source replaces its grid when it drops loaded voxels.
    const openvdb::math::Transform xform = source.grid().transform();

    stats = RenderStats{};
    stats.device = mContext.info().name;
    std::optional<device::Path> tuned;
    if (!s.path && !s.tunedPaths.empty())
        tuned = lookupTunedPath(s.tunedPaths, tunedPathKey(mContext.info(), config));
    const device::Path path = s.path ? *s.path : tuned ? *tuned : autoPath();
    stats.path = device::pathName(path);
    const bool byDeviceRule = !s.path && !tuned;
    stats.pathSource = s.path ? "option" : tuned ? "tuned" : "device";
    stats.filter = filter.name;
    stats.brickSize = s.brickSize;
    stats.haloLo = config.lo;
    stats.haloHi = config.hi;

    // Bricks: cover the topology, drop those outside the view.
    const auto coverStart = Clock::now();
    const brick::BrickLayout layout =
        brick::anchoredLayout(source.grid(), s.brickSize, config.lo, config.hi);
    const brick::BrickSet set = brick::coverActiveTopology(source.grid(), layout);
    stats.bricksTotal = set.keys.size();
    stats.bricksCulledEmpty = latticeVolume(set.keyBounds) - set.keys.size();
    std::vector<std::uint32_t> visible;  // indices into set.keys
    std::vector<PixelRect> rects;
    auto rectOf = [&](const openvdb::CoordBBox& cells) {
        return brickPixels(camera, xform, geometry, cells);
    };
    for (std::uint32_t i = 0; i < set.keys.size(); ++i) {
        const PixelRect r = rectOf(set.ownedCells(set.keys[i]));
        if (r.empty())
            continue;
        visible.push_back(i);
        rects.push_back(r);
    }
    stats.bricksCulledFrustum = set.keys.size() - visible.size();
    stats.haloOverhead = static_cast<double>(layout.voxels()) /
                             (static_cast<double>(layout.size) * layout.size * layout.size) -
                         1.0;
    // Front-to-back layers over the visible bricks (indices into `visible`).
    brick::BrickSet visibleSet;
    visibleSet.layout = layout;
    for (std::uint32_t i : visible) {
        visibleSet.keys.push_back(set.keys[i]);
        visibleSet.keyBounds.expand(set.keys[i]);
    }
    const brick::Layers layers = frameLayers(geometry, visibleSet);
    double brickSeconds = secondsSince(coverStart);

    // Budgets. Device: frame buffers, work lists of the batches in flight, the pool.
    const device::DeviceInfo& info = mContext.info();
    const int width = geometry.width, height = geometry.height, tile = s.tile;
    const std::uint64_t slotBytes = layout.voxels() * sizeof(float);
    const std::uint64_t frameBytes = device::frameDeviceBytes(width, height, tile, tf.table.size());
    const int tilesX = (width + tile - 1) / tile, tilesY = (height + tile - 1) / tile;
    const std::uint64_t imageTiles = static_cast<std::uint64_t>(tilesX) * tilesY;
    const std::uint64_t workReserve =
        frameReserveBytes(width, height, tile, tf.table.size()) - frameBytes;
    const std::uint64_t perSlot = slotBytes + sizeof(McBrick);
    const std::uint64_t deviceBudget =
        s.deviceMemory > 0 ? s.deviceMemory : info.globalMemoryBytes / 4 * 3;
    const std::uint64_t deviceMinimum = frameBytes + workReserve + perSlot;
    if (deviceBudget < deviceMinimum) {
        MC_THROW(InputError, s.deviceMemory > 0 ? "--device-memory " : "the device's memory ",
                 mib(deviceBudget), " is too small for this frame: it needs at least ",
                 mib(deviceMinimum), " (", mib(frameBytes), " of frame buffers for ", width, "x",
                 height, ", ", mib(workReserve), " of work lists, ", mib(slotBytes),
                 " for one brick of ", layout.dim(), "^3 voxels)");
    }
    std::uint64_t slotsFit = (deviceBudget - frameBytes - workReserve) / perSlot;
    if (info.maxAllocBytes > 0)
        slotsFit = std::min<std::uint64_t>(slotsFit, info.maxAllocBytes / slotBytes);
    if (slotsFit == 0) {
        MC_THROW(InputError, "a brick of ", layout.dim(), "^3 voxels (", mib(slotBytes),
                 ") is larger than the device's largest buffer (", mib(info.maxAllocBytes),
                 "): use a smaller --brick");
    }
    const auto poolSlots = static_cast<std::uint32_t>(std::min<std::uint64_t>(
        {slotsFit, std::max<std::uint64_t>(set.keys.size(), 1), 0xffffffffu}));
    stats.deviceBudgetBytes = deviceBudget;
    stats.deviceReserveBytes = frameBytes + workReserve;
    stats.poolSlots = poolSlots;

    // Host: the grid as loaded plus staging; a delayed grid drops its loaded voxels when full.
    const std::uint64_t hostBudget = s.hostMemory;
    const std::uint64_t leafPerBrick = source.delayed() ? leafBytesPerBrick(layout) : 0;
    std::size_t hostChunk = std::numeric_limits<std::size_t>::max();
    if (hostBudget > 0) {
        const std::uint64_t minimum = source.baseBytes() + slotBytes + leafPerBrick;
        if (hostBudget < minimum) {
            MC_THROW(InputError, "--host-memory ", mib(hostBudget),
                     " is too small: it needs at least ", mib(minimum), " (",
                     mib(source.baseBytes()),
                     source.delayed() ? " for the grid's topology, " : " for the grid, ",
                     mib(slotBytes + leafPerBrick), " for one brick)");
        }
        hostChunk = static_cast<std::size_t>((hostBudget - source.baseBytes()) /
                                             (slotBytes + leafPerBrick));
    }
    stats.hostBudgetBytes = hostBudget;

    // Resident bricks belong to one source and one layout; anything else starts empty.
    if (st.sourceId != source.identity() || !sameLayout(st.layout, layout)) {
        st.slots = brick::SlotCache(0);
        st.slotCells.clear();
        st.ranges.clear();
        st.sourceId = source.identity();
        st.layout = layout;
    }
    device::Raycaster& raycaster = st.raycaster;
    if (raycaster.ensurePool(poolSlots, layout.voxels()) || st.slots.capacity() != poolSlots) {
        st.slots = brick::SlotCache(poolSlots);
        st.slotCells.assign(poolSlots, brick::CellRanges{});
    }
    raycaster.setControlBudget(workReserve);

    const double buildBefore = mPrograms.buildSeconds();
    const device::MarchCopies copies = s.marchCopies.value_or(device::defaultMarchCopies(info));
    stats.marchCopies = device::marchCopiesName(copies);
    stats.marchRaysPerItem = device::marchRaysPerItem(copies, config.planeSums());
    raycaster.setProgram(config.programOptions(), config.marchSlices(), stats.marchRaysPerItem,
                         copies);
    stats.buildSeconds = mPrograms.buildSeconds() - buildBefore;

    McFrame frame = toDeviceFrame(geometry, s.tile, static_cast<float>(plan.tauMax));
    frame.tfLo = static_cast<float>(tf.lo);
    frame.tfScale = static_cast<float>(1.0 / (tf.hi - tf.lo));
    frame.tfSize = tf.size();
    frame.brickDim = layout.dim();
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            frame.indexToWorld[4 * r + c] = static_cast<float>(geometry.indexToWorld[r][c]);
        }
    }
    frame.shading = plan.shading;
    setDeviceMode(frame, plan.mode);
    raycaster.beginFrame(frame, tf.table);

    // Bricks whose values all classify as transparent contribute nothing. The range a filter
    // can reconstruct from a brick's taps is its value range, widened by the filter's
    // overshoot (cubic interpolation leaves the data range).
    const double overshoot = filters::overshootBound(config.value);
    // Only dvr skips them: mip and iso read every sample's value.
    const bool cullsTransparent = s.cullTransparent && plan.mode.mode == RenderMode::Dvr;
    auto transparentValues = [&](double mn, double mx) {
        const double span = mx - mn;
        return std::isfinite(span) &&
               tf.maxSigma(mn - overshoot * span, mx + overshoot * span) <= 0.0;
    };
    auto transparent = [&](const brick::BrickRange& r) {
        return cullsTransparent && !r.nonFinite && transparentValues(r.min, r.max);
    };
    // In a brick that is not transparent, the samples of its transparent 8^3 cells have zero
    // extinction and add nothing (mc_composite): only the bounding box of its other cells is
    // sampled, which takes fewer planes, tiles and loads where a brick is partly empty. Empty
    // when every cell is transparent; everything it owns without cell ranges.
    auto cellsToSample = [&](const openvdb::Coord& key, const brick::BrickRange& range,
                             const brick::CellRanges& cells) {
        if (!cullsTransparent || range.nonFinite)
            return set.ownedCells(key);
        return brick::ownedCellsWhere(
            set, key, cells, [&](float mn, float mx) { return !transparentValues(mn, mx); });
    };
    std::vector<openvdb::CoordBBox> sampledBox(visible.size());  // of the kept bricks
    // Tiles whose rays have all stopped (read back after each layer): nothing behind them is
    // extracted, uploaded or launched. A stopped ray takes no further samples, so the image
    // is the same.
    const bool cullOccluded = s.cullOccluded && std::isfinite(frame.tauMax);  // mip never stops
    std::vector<std::uint8_t> stopped(imageTiles, 0);
    bool flagsPending = false;
    auto forLiveTiles = [&](const PixelRect& r, auto&& fn) {
        for (int ty = (r.y0 / tile) * tile; ty < r.y1; ty += tile) {
            for (int tx = (r.x0 / tile) * tile; tx < r.x1; tx += tile) {
                if (!stopped[static_cast<std::size_t>(ty / tile) * tilesX + tx / tile])
                    fn(tx, ty);
            }
        }
    };
    auto liveTiles = [&](const PixelRect& r) {
        std::uint64_t n = 0;
        forLiveTiles(r, [&](int, int) { ++n; });
        return n;
    };
    auto occluded = [&](std::uint32_t b) { return cullOccluded && liveTiles(rects[b]) == 0; };

    // Local memory a march group may use: the ring, within the device's local memory (less a
    // little for the kernel's own __local arrays). A window side is capped so that any
    // combination of sides fits.
    std::uint64_t localBudget = info.localMemoryBytes > 1024 ? info.localMemoryBytes - 512 : 0;
    if (s.localMemoryLimit > 0)
        localBudget = std::min(localBudget, s.localMemoryLimit);
    const int sideCap = static_cast<int>(
        std::sqrt(static_cast<double>(localBudget) / (sizeof(float) * config.marchSlices())));
    const std::uint64_t batchWorkCap = workReserve / sizeof(McWork) / 2;
    // `auto` by the device rule where local memory is ordinary RAM: a march tile whose window
    // is wide next to its rays (a pixel covering about three voxels or more) costs more in loads
    // and plane sums than it saves, so such tiles go to direct (the same samples and image).
    const bool wideTilesDirect =
        path == device::Path::March && byDeviceRule && !info.localMemoryOnChip;
    const std::int64_t wideWindow = static_cast<std::int64_t>(kMarchWindowPerRay * s.tile * s.tile);

    RenderProgress prog;
    prog.layers = layers.size();
    prog.bricks = visible.size();
    // Leaf bytes a delayed grid may have loaded: what it holds already (the value range of a
    // preset reads leaves, and a previous frame may have left some), then an upper bound a brick.
    const std::uint64_t heldAtStart = source.delayed() ? source.memoryBytes() : 0;
    std::uint64_t loadedEstimate =
        heldAtStart > source.baseBytes() ? heldAtStart - source.baseBytes() : 0;
    std::vector<McWork> direct, lockstep;
    std::map<std::pair<int, int>, std::vector<McWork>> march;  // by rounded window size
    for (const auto& layer : layers) {
        std::vector<std::uint32_t> candidates;
        for (std::uint32_t b : layer) {
            const auto known = st.ranges.find(visibleSet.keys[b]);
            if (known != st.ranges.end() && transparent(known->second)) {
                ++stats.bricksCulledTransparent;
            } else if (occluded(b)) {
                ++stats.bricksCulledOccluded;
            } else {
                candidates.push_back(b);
                continue;
            }
            ++prog.bricksDone;
        }
        bool launchedInLayer = false;
        std::size_t next = 0;
        while (next < candidates.size()) {
            // A batch: no more bricks than the pool holds, than the host budget stages, or
            // than the work lists take.
            std::vector<std::uint32_t> batch, toExtract;
            std::uint64_t work = 0;
            while (next < candidates.size() && batch.size() < poolSlots) {
                const std::uint32_t b = candidates[next];
                const bool resident = st.slots.find(visibleSet.keys[b]).has_value();
                const std::uint64_t w = liveTiles(rects[b]);
                if (!batch.empty() &&
                    (work + w > batchWorkCap || (!resident && toExtract.size() >= hostChunk)))
                    break;
                batch.push_back(b);
                if (!resident)
                    toExtract.push_back(b);
                work += w;
                ++next;
            }
            prog.bricksDone += batch.size();

            // Extract what the pool lacks (in parallel), within the host budget.
            const auto extractStart = Clock::now();
            if (hostBudget > 0 && !toExtract.empty()) {
                const std::uint64_t need = toExtract.size() * (slotBytes + leafPerBrick);
                if (source.baseBytes() + loadedEstimate + raycaster.stagingBytesInFlight() + need >
                    hostBudget) {
                    if (source.delayed() && loadedEstimate > 0) {
                        stats.peakHostBytes =
                            std::max(stats.peakHostBytes,
                                     source.memoryBytes() + raycaster.stagingBytesInFlight());
                        source.releaseVoxels();
                        ++stats.gridReleases;
                        loadedEstimate = 0;
                    }
                    while (raycaster.stagingBytesInFlight() > 0 &&
                           source.baseBytes() + raycaster.stagingBytesInFlight() + need >
                               hostBudget) {
                        raycaster.finishUploads();
                    }
                }
            }
            auto staging = std::make_shared<std::vector<float>>(toExtract.size() * layout.voxels());
            std::map<std::uint32_t, std::size_t> stagingOffset;
            std::map<std::uint32_t, brick::CellRanges> freshCells;  // cell ranges extracted now
            if (!toExtract.empty()) {
                std::vector<std::uint32_t> keysIdx;
                for (std::size_t i = 0; i < toExtract.size(); ++i) {
                    keysIdx.push_back(visible[toExtract[i]]);
                    stagingOffset[toExtract[i]] = i * layout.voxels();
                }
                std::vector<brick::BrickRange> ranges =
                    brick::extractBricks(source.grid(), set, keysIdx, staging->data());
                for (std::size_t i = 0; i < toExtract.size(); ++i) {
                    freshCells[toExtract[i]] = std::exchange(ranges[i].cells, {});
                    st.ranges[visibleSet.keys[toExtract[i]]] = std::move(ranges[i]);
                }
                stats.bricksExtracted += toExtract.size();
                loadedEstimate += toExtract.size() * leafPerBrick;
                const std::uint64_t held =
                    (source.delayed() ? source.memoryBytes() : source.baseBytes()) +
                    raycaster.stagingBytesInFlight() + staging->size() * sizeof(float);
                stats.peakHostBytes = std::max(stats.peakHostBytes, held);
            }
            brickSeconds += secondsSince(extractStart);

            // The flags of the previous layer: read now, so that the extraction above ran
            // while the device finished that layer.
            if (flagsPending) {
                stopped = raycaster.readStoppedTiles();
                flagsPending = false;
            }

            // Keep what is visible and not transparent; resident bricks take their slots
            // first so that the uploads of this batch cannot evict them.
            std::vector<std::uint32_t> kept;
            for (std::uint32_t b : batch) {
                const openvdb::Coord& key = visibleSet.keys[b];
                const brick::BrickRange& range = st.ranges.at(key);
                const bool wholeTransparent = transparent(range);
                if (!wholeTransparent) {
                    // Its cells' ranges: extracted now, or kept with its pool slot.
                    static const brick::CellRanges none;
                    const brick::CellRanges* cells = &none;
                    if (const auto fresh = freshCells.find(b); fresh != freshCells.end())
                        cells = &fresh->second;
                    else if (const auto slot = st.slots.find(key))
                        cells = &st.slotCells[*slot];
                    sampledBox[b] = cellsToSample(key, range, *cells);
                }
                if (wholeTransparent || sampledBox[b].empty()) {
                    ++stats.bricksCulledTransparent;
                } else if (occluded(b)) {
                    ++stats.bricksCulledOccluded;
                } else {
                    kept.push_back(b);
                }
            }
            std::stable_partition(kept.begin(), kept.end(), [&](std::uint32_t b) {
                return st.slots.find(visibleSet.keys[b]).has_value();
            });
            st.slots.beginBatch();
            std::vector<McBrick> descs;
            direct.clear();
            lockstep.clear();
            march.clear();
            for (std::uint32_t b : kept) {
                const openvdb::Coord& key = visibleSet.keys[b];
                const auto lookup = st.slots.acquire(key);
                MC_CHECK(lookup.has_value());
                if (lookup->resident) {
                    ++stats.bricksReused;
                } else {
                    raycaster.uploadBrick(lookup->slot, staging, stagingOffset.at(b));
                    const auto fresh = freshCells.find(b);
                    st.slotCells[lookup->slot] =
                        fresh != freshCells.end() ? std::move(fresh->second) : brick::CellRanges{};
                    ++stats.bricksUploaded;
                }
                const auto descIndex = static_cast<mc_u32>(descs.size());
                const openvdb::Coord coreMin = layout.coreOrigin(key) - geometry.origin;
                const openvdb::CoordBBox& owned = sampledBox[b];
                const openvdb::Coord ownMin = owned.min() - geometry.origin;
                const openvdb::Coord ownMax = owned.max() + openvdb::Coord(1) - geometry.origin;
                descs.push_back(McBrick{{coreMin.x(), coreMin.y(), coreMin.z(), 0},
                                        {ownMin.x(), ownMin.y(), ownMin.z(), 0},
                                        {ownMax.x(), ownMax.y(), ownMax.z(), 0},
                                        lookup->slot,
                                        0,
                                        0,
                                        0});
                PixelRect rect = rectOf(owned);  // within rects[b]: `owned` is a sub-box
                rect.x0 = std::max(rect.x0, rects[b].x0);
                rect.y0 = std::max(rect.y0, rects[b].y0);
                rect.x1 = std::min(rect.x1, rects[b].x1);
                rect.y1 = std::min(rect.y1, rects[b].y1);
                forLiveTiles(rect, [&](int tx, int ty) {
                    const int axis = geometry.axisAt(tx, ty);
                    ++stats.tiles;
                    if (path == device::Path::Direct) {
                        direct.push_back(McWork{descIndex, tx, ty, mc_work_march(axis, 1)});
                        return;
                    }
                    const int dir = tileDirection(geometry, tx, ty, s.tile, axis);
                    if (dir == 0) {  // rays of the tile run both ways: one ray per work-item
                        ++stats.tilesFallback;
                        direct.push_back(McWork{descIndex, tx, ty, mc_work_march(axis, 1)});
                        return;
                    }
                    const McWork item{descIndex, tx, ty, mc_work_march(axis, dir)};
                    if (path == device::Path::Lockstep) {
                        lockstep.push_back(item);
                        return;
                    }
                    const MarchWindow w = marchWindow(geometry, tx, ty, s.tile, axis, coreMin,
                                                      layout.size, config.lo, config.hi);
                    if (w.fast > sideCap || w.slow > sideCap) {  // footprint too large
                        ++stats.tilesFallback;
                        lockstep.push_back(item);
                        return;
                    }
                    if (wideTilesDirect &&
                        static_cast<std::int64_t>(w.fast) * w.slow > wideWindow) {
                        ++stats.tilesWideDirect;
                        direct.push_back(McWork{descIndex, tx, ty, mc_work_march(axis, 1)});
                        return;
                    }
                    // Launches share one window size: round up to limit their number.
                    auto round8 = [&](int v) { return std::min((v + 7) / 8 * 8, sideCap); };
                    march[{round8(w.fast), round8(w.slow)}].push_back(item);
                });
            }
            stats.peakPoolBytes =
                std::max<std::uint64_t>(stats.peakPoolBytes, st.slots.used() * slotBytes);
            if (descs.empty())
                continue;
            raycaster.setBrickDescs(descs);
            raycaster.launch(device::Path::Direct, direct);
            raycaster.launch(device::Path::Lockstep, lockstep);
            for (const auto& [size, items] : march)
                raycaster.launch(device::Path::March, items, size.first, size.second);
            stats.bricksRendered += descs.size();
            ++stats.batches;
            launchedInLayer = true;
        }
        if (launchedInLayer) {
            ++stats.layers;
            if (cullOccluded) {
                raycaster.enqueueStoppedTiles();
                flagsPending = true;
            }
        }
        ++prog.layersDone;
        if (progress) {
            prog.bytesUploaded = raycaster.stats().brickBytesUploaded;
            prog.seconds = secondsSince(frameStart);
            progress(prog);
        }
    }
    std::vector<float> aux;
    const std::vector<float> accum = raycaster.finish(&aux);
    stats.brickSeconds = brickSeconds;
    stats.launches = raycaster.stats().launches;
    stats.workGroups = raycaster.stats().workGroups;
    stats.uploadSeconds = raycaster.stats().uploadSeconds;
    stats.kernelSeconds = raycaster.stats().kernelSeconds;
    stats.readSeconds = raycaster.stats().readSeconds;
    stats.bytesUploaded = raycaster.stats().brickBytesUploaded;
    stats.controlBytesUploaded = raycaster.stats().controlBytesUploaded;
    stats.samples = raycaster.samples();
    stats.globalVoxelReads = raycaster.globalVoxelReads();
    stats.localBytesPerGroup = raycaster.stats().localBytesPerGroup;
    if (!source.delayed())
        stats.peakHostBytes = std::max(stats.peakHostBytes, source.baseBytes());
    stats.peakRssBytes = peakRssBytes();

    io::Image image = imageFromAccumulators(accum, aux, geometry.width, geometry.height, plan.mode);
    addModeAttributes(image, plan.mode);
    image.attributes["vdbmarch:filter"] = filter.name;
    image.attributes["vdbmarch:path"] = stats.path;
    image.attributes["vdbmarch:step"] = std::to_string(s.step);
    image.attributes["vdbmarch:brick"] = std::to_string(s.brickSize);
    image.attributes["vdbmarch:transfer"] = tf.name;
    image.attributes["vdbmarch:camera"] = camera.asOptions();
    stats.renderSeconds = secondsSince(frameStart);
    // Host work (bricking, enqueueing copies) and device work (kernels) that ran at the same
    // time: their sum beyond the frame's wall time.
    stats.overlapSeconds =
        std::max(0.0, stats.brickSeconds + stats.uploadSeconds + stats.kernelSeconds +
                          stats.readSeconds + stats.buildSeconds - stats.renderSeconds);
    return image;
}

}  // namespace vdbmarch::render
