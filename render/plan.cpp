#include "render/plan.h"

#include "base/errors.h"
#include "filters/voxel_policy.h"
#include "render/tuned_paths.h"

#include <openvdb/tools/Count.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <tuple>
#include <unistd.h>

namespace vdbmarch::render {

std::pair<double, double> presetRange(double min, double max) {
    double lo = std::min(0.0, min), hi = max;
    if (!std::isfinite(lo))
        lo = 0.0;
    if (!std::isfinite(hi) || !(hi > lo))
        hi = lo + 1.0;
    return {lo, hi};
}

namespace {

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
    return planCheckedFrame(grid, s);
}

FramePlan planCheckedFrame(const openvdb::FloatGrid& grid, const RenderSettings& s) {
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
bool isTransferFile(const std::string& transfer) {
    std::error_code ec;
    return std::filesystem::is_regular_file(transfer, ec);
}

}  // namespace

std::optional<std::pair<double, double>> streamedValueRange(io::GridSource& source,
                                                            std::uint64_t hostBytes) {
    return streamedValueRange(source, hostBytes, 0, 1);
}

std::optional<std::pair<double, double>> streamedValueRange(io::GridSource& source,
                                                            std::uint64_t hostBytes,
                                                            std::size_t part,
                                                            std::size_t parts) {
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
    std::size_t done = 0, last = 0;
    for (bool first = true;; first = false) {
        std::vector<const Leaf*> leaves;
        source.grid().tree().getNodes(leaves);
        // The part's leaves, in the tree's order (the same after a release re-reads it).
        if (first) {
            done = leaves.size() * part / parts;
            last = leaves.size() * (part + 1) / parts;
        }
        if (done >= last)
            break;
        const std::size_t end = std::min(last, done + std::min(piece, last - done));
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
        if (hostBytes > 0 && done < last) {
            leaves.clear();
            source.releaseVoxels();
        }
    }
    if (!any)
        return std::nullopt;
    return std::pair<double, double>{lo, hi};
}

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

bool streamsValueRange(const RenderSettings& s, const io::GridSource& source) {
    return source.delayed() && !s.tfRange && !isTransferFile(s.transfer);
}

RenderSettings settingsForSource(const RenderSettings& settings,
                                 io::GridSource& source,
                                 std::optional<std::pair<double, double>>& streamedRange) {
    RenderSettings s = settings;
    if (streamsValueRange(s, source)) {
        if (!streamedRange) {
            const auto range = streamedValueRange(source, s.hostMemory);
            streamedRange = range ? presetRange(range->first, range->second)
                                  : std::pair<double, double>{0.0, 1.0};
        }
        s.tfRange = streamedRange;
    }
    return s;
}

PathChoice choosePath(const RenderSettings& s,
                      const device::DeviceInfo& info,
                      const filters::FilterConfig& filters) {
    if (s.path)
        return PathChoice{*s.path, "option", false};
    if (!s.tunedPaths.empty()) {
        if (const auto tuned = lookupTunedPath(s.tunedPaths, tunedPathKey(info, filters)))
            return PathChoice{*tuned, "tuned", false};
    }
    return PathChoice{autoPath(), "device", true};
}

std::uint64_t deviceMemoryBudget(std::uint64_t requested, const device::DeviceInfo& info) {
    const std::uint64_t fallback = info.globalMemoryBytes / 4 * 3;
    if (requested == 0 || (info.globalMemoryBytes > 0 && requested > info.globalMemoryBytes))
        return fallback;
    return requested;
}

bool deviceMemoryIsHostMemory(const device::DeviceInfo& info) {
    return info.type == "cpu" || info.hostUnifiedMemory;
}

std::uint64_t defaultDeviceMemory(const device::DeviceInfo& info,
                                  std::uint64_t needBytes,
                                  std::uint64_t minimumBytes,
                                  std::uint64_t hostAvailableBytes) {
    const std::uint64_t share = deviceMemoryBudget(0, info);
    if (!deviceMemoryIsHostMemory(info))
        return share;
    std::uint64_t cap = kHostPoolCapBytes;
    if (hostAvailableBytes > 0)
        cap = std::min(cap, hostAvailableBytes / kHostPoolShareDivisor);
    if (share > 0)
        cap = std::min(cap, share);
    return std::max(minimumBytes, std::min(needBytes, cap));
}

std::uint64_t availableHostMemory() {
    std::ifstream in("/proc/meminfo");
    std::string key;
    std::uint64_t kib = 0;
    std::string unit;
    while (in >> key >> kib) {
        std::getline(in, unit);
        if (key == "MemAvailable:")
            return kib * 1024;
    }
    const long pages = ::sysconf(_SC_AVPHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
    return pages > 0 && page > 0 ? static_cast<std::uint64_t>(pages) * page : 0;
}

std::vector<std::string> deviceWarnings(const RenderSettings& s, const device::DeviceInfo& info) {
    std::vector<std::string> out;
    if (s.deviceMemory > 0 && deviceMemoryBudget(s.deviceMemory, info) != s.deviceMemory) {
        auto gib = [](std::uint64_t bytes) {
            std::ostringstream m;
            m.precision(1);
            m << std::fixed << static_cast<double>(bytes) / (1ull << 30) << " GiB";
            return m.str();
        };
        out.push_back("--device-memory " + gib(s.deviceMemory) + " is more than the memory of '" +
                      info.name + "' (" + gib(info.globalMemoryBytes) +
                      "): using the default instead (" +
                      (deviceMemoryIsHostMemory(info)
                           ? std::string("what the frame's bricks need, within a share of the "
                                         "free memory")
                           : gib(deviceMemoryBudget(0, info)) + ", three quarters of it") +
                      ")");
    }
    return out;
}

McFrame deviceFrame(const FramePlan& plan, int tile, int brickDim) {
    const FrameGeometry& g = plan.geometry;
    McFrame frame = toDeviceFrame(g, tile, static_cast<float>(plan.tauMax));
    frame.tfLo = static_cast<float>(plan.tf.lo);
    frame.tfScale = static_cast<float>(1.0 / (plan.tf.hi - plan.tf.lo));
    frame.tfSize = plan.tf.size();
    frame.brickDim = brickDim;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c)
            frame.indexToWorld[4 * r + c] = static_cast<float>(g.indexToWorld[r][c]);
    }
    frame.shading = plan.shading;
    setDeviceMode(frame, plan.mode);
    return frame;
}

}  // namespace vdbmarch::render
