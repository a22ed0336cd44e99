#include "distributed/session.h"

#include "base/clock.h"
#include "base/errors.h"
#include "device/context.h"
#include "distributed/composite.h"
#include "distributed/kd_tree.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <new>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <vector>

#if MC_HAVE_MPI
#include <mpi.h>
#endif

namespace vdbmarch::distributed {

namespace {

int envInt(const char* name) {
    const char* v = std::getenv(name);
    return v ? std::atoi(v) : 0;
}

// The kinds of error a collective phase passes on, so that every rank throws the same type.
enum Kind : int { kNone = 0, kInput, kIo, kNoDevice, kDevice, kOutOfMemory, kOther };

[[noreturn]] void rethrow(int kind, const std::string& message) {
    switch (kind) {
        case kInput:
            throw InputError(message);
        case kIo:
            throw IoError(message);
        case kNoDevice:
            throw NoDeviceError(message);
        case kDevice:
            throw DeviceError(message);
        case kOutOfMemory:
            throw std::bad_alloc();
        default:
            throw std::runtime_error(message);
    }
}

std::ostream& nullStream() {
    static std::ostringstream sink;
    sink.str("");
    return sink;
}

#if MC_HAVE_MPI
// The rule of the frame being composited: MPI's user operations take no argument of their own.
CompositeRule gRule;

void compositeOp(void* in, void* inout, int* len, MPI_Datatype*) {
    // MPI applies a non-commutative operation as inout = in op inout, `in` from the lower rank
    // of the communicator: the one nearer the eye.
    compositeOver(gRule, static_cast<const float*>(in), static_cast<float*>(inout),
                  static_cast<std::size_t>(*len));
}
#endif
}  // namespace

struct Session::Gathered {
    std::vector<std::string> json;  ///< render::statsJson of each rank (rank 0 only)
    std::vector<double> renderSeconds, compositeSeconds;
    std::vector<std::uint64_t> bricksRendered, samples, domainBricks, peakHost, peakRss, sent;
};

Session::Session() {
#if MC_HAVE_MPI
    // Started by mpirun with more than one process: Open MPI sets OMPI_COMM_WORLD_SIZE, other
    // launchers PMI_SIZE. One process makes no MPI call at all.
    const int size = std::max(envInt("OMPI_COMM_WORLD_SIZE"), envInt("PMI_SIZE"));
    if (size > 1) {
        int initialised = 0;
        MPI_Initialized(&initialised);
        if (!initialised)
            MPI_Init(nullptr, nullptr);
        MPI_Comm_rank(MPI_COMM_WORLD, &mRank);
        MPI_Comm_size(MPI_COMM_WORLD, &mSize);
        // The rank among the processes of this node (those that share its memory), from MPI
        // itself rather than a launcher's variable, so that any MPI gives each rank its GPU.
        MPI_Comm node = MPI_COMM_NULL;
        MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, mRank, MPI_INFO_NULL, &node);
        if (node != MPI_COMM_NULL) {
            MPI_Comm_rank(node, &mLocalRank);
            MPI_Comm_free(&node);
        }
    }
#endif
}

Session::~Session() {
#if MC_HAVE_MPI
    if (active()) {
        int finalised = 0;
        MPI_Finalized(&finalised);
        if (!finalised)
            MPI_Finalize();
    }
#endif
}

Session& Session::get() {
    static Session session;
    return session;
}

std::ostream& errorStream() {
    return Session::get().writes() ? std::cerr : nullStream();
}

void Session::collective(const std::function<void()>& fn) {
    if (!active()) {
        fn();
        return;
    }
    int kind = kNone;
    std::string message;
    try {
        fn();
    } catch (const InputError& e) {
        kind = kInput, message = e.what();
    } catch (const IoError& e) {
        kind = kIo, message = e.what();
    } catch (const NoDeviceError& e) {
        kind = kNoDevice, message = e.what();
    } catch (const DeviceError& e) {
        kind = kDevice, message = e.what();
    } catch (const std::bad_alloc&) {
        kind = kOutOfMemory;
    } catch (const std::exception& e) {
        kind = kOther, message = e.what();
    }
#if MC_HAVE_MPI
    // The lowest failing rank speaks for all.
    const int mine = kind == kNone ? mSize : mRank;
    int first = mSize;
    MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (first == mSize)
        return;
    MPI_Bcast(&kind, 1, MPI_INT, first, MPI_COMM_WORLD);
    int length = static_cast<int>(message.size());
    MPI_Bcast(&length, 1, MPI_INT, first, MPI_COMM_WORLD);
    message.resize(static_cast<std::size_t>(length));
    MPI_Bcast(message.data(), length, MPI_CHAR, first, MPI_COMM_WORLD);
    rethrow(kind,
            message + " (rank " + std::to_string(first) + " of " + std::to_string(mSize) + ")");
#else
    rethrow(kind, message);
#endif
}

std::string rankDeviceSelector(const std::string& selector,
                               const std::vector<std::string>& deviceTypes,
                               int localRank) {
    if (!selector.empty())
        return selector;
    std::vector<int> gpus;
    for (std::size_t i = 0; i < deviceTypes.size(); ++i) {
        if (deviceTypes[i] == "gpu")
            gpus.push_back(static_cast<int>(i));
    }
    if (gpus.size() < 2)
        return selector;
    return std::to_string(gpus[static_cast<std::size_t>(std::max(0, localRank)) % gpus.size()]);
}

std::string Session::deviceSelector(const std::string& selector) const {
    if (!active() || !selector.empty())
        return selector;
    std::vector<std::string> types;
    for (const device::DeviceInfo& d : device::listDevices())
        types.push_back(d.type);
    return rankDeviceSelector(selector, types, mLocalRank);
}

io::Image Session::render(render::Renderer& renderer,
                          io::GridSource& source,
                          const render::RenderSettings& settings,
                          render::RenderStats& stats,
                          const render::ProgressCallback& progress) {
    if (!active())
        return renderer.render(source, settings, stats, progress);
#if MC_HAVE_MPI
    // The frame's decomposition, made inside the renderer's schedule from the topology it
    // covers (the same on every rank, so every rank makes the same tree and order).
    std::vector<int> order;
    CompositeRule rule;
    render::ModePlan modePlan;
    int width = 0, height = 0;
    render::RenderSettings s = settings;
    s.brickDomain = [&](brick::BrickSet& set, const render::FramePlan& plan) {
        const KdTree tree(set, mSize);
        order = tree.visibilityOrder(plan.geometry, set.layout);
        rule.mode = plan.mode.mode;
        rule.tauMax = static_cast<float>(plan.tauMax);
        modePlan = plan.mode;
        width = plan.geometry.width;
        height = plan.geometry.height;
        mComposite.domainBricks = tree.bricks(mRank);
        // iso: the bricks in front that hold the sample before a ray's first in the domain,
        // within a step (a plane's sample lies within `step` voxels of the previous along each
        // axis of a ray whose sampling axis is its dominant one; two steps for the blocks'
        // shared axis).
        const int shell = plan.mode.mode == render::RenderMode::Iso
                              ? 1 + static_cast<int>(2.0 * settings.step / set.layout.size)
                              : 0;
        keepDomain(set, tree, mRank, order, shell);
    };
    // A transfer preset over a delayed-loading file needs the grid's value range: each rank
    // reads its part of the leaves once, instead of every rank reading them all.
    if (render::streamsValueRange(s, source)) {
        if (!mRange || mRangeSource != source.identity()) {
            std::optional<std::pair<double, double>> part;
            collective([&] {
                part = render::streamedValueRange(source, s.hostMemory,
                                                  static_cast<std::size_t>(mRank),
                                                  static_cast<std::size_t>(mSize));
            });
            double lo = part ? part->first : std::numeric_limits<double>::infinity();
            double hi = part ? part->second : -std::numeric_limits<double>::infinity();
            MPI_Allreduce(MPI_IN_PLACE, &lo, 1, MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
            MPI_Allreduce(MPI_IN_PLACE, &hi, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
            mRange = lo <= hi ? render::presetRange(lo, hi) : std::pair<double, double>{0.0, 1.0};
            mRangeSource = source.identity();
        }
        s.tfRange = mRange;
    }
    io::Image image;
    render::FrameAccumulators partial;
    collective([&] { image = renderer.render(source, s, stats, progress, &partial); });

    // Pixels of 8 floats, acc then aux, copied on the machine's cores (as on the way out).
    const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    partial.acc.resize(4 * pixels, 0.0f);
    partial.aux.resize(4 * pixels, 0.0f);
    std::vector<float> buffer(pixels * kPixelFloats);
    tbb::parallel_for(std::size_t{0}, pixels, [&](std::size_t i) {
        std::copy_n(&partial.acc[4 * i], 4, &buffer[kPixelFloats * i]);
        std::copy_n(&partial.aux[4 * i], 4, &buffer[kPixelFloats * i + 4]);
    });
    partial = {};

    // A communicator ranked front to back: a non-commutative reduction combines its ranks'
    // buffers in rank order.
    const auto start = Clock::now();
    int position = 0, rootPosition = 0;
    for (std::size_t i = 0; i < order.size(); ++i) {
        if (order[i] == mRank)
            position = static_cast<int>(i);
        if (order[i] == 0)
            rootPosition = static_cast<int>(i);
    }
    MPI_Comm ordered;
    MPI_Comm_split(MPI_COMM_WORLD, 0, position, &ordered);
    MPI_Datatype pixel;
    MPI_Type_contiguous(kPixelFloats, MPI_FLOAT, &pixel);
    MPI_Type_commit(&pixel);
    MPI_Op over;
    MPI_Op_create(&compositeOp, 0, &over);
    gRule = rule;
    MPI_Reduce(mRank == 0 ? MPI_IN_PLACE : buffer.data(), buffer.data(), static_cast<int>(pixels),
               pixel, over, rootPosition, ordered);
    MPI_Op_free(&over);
    MPI_Type_free(&pixel);
    MPI_Comm_free(&ordered);
    mComposite.seconds = secondsSince(start);
    mComposite.bytesSent = mRank == 0 ? 0 : buffer.size() * sizeof(float);

    if (mRank != 0)
        return io::Image{};
    std::vector<float> acc(4 * pixels), aux(4 * pixels);
    tbb::parallel_for(std::size_t{0}, pixels, [&](std::size_t i) {
        std::copy_n(&buffer[kPixelFloats * i], 4, &acc[4 * i]);
        std::copy_n(&buffer[kPixelFloats * i + 4], 4, &aux[4 * i]);
    });
    io::Image composited =
        render::imageFromAccumulators(std::move(acc), aux, width, height, modePlan);
    composited.attributes = std::move(image.attributes);
    composited.attributes["vdbmarch:ranks"] = std::to_string(mSize);
    return composited;
#else
    return renderer.render(source, settings, stats, progress);
#endif
}

Session::Gathered Session::gather(const render::RenderStats& stats,
                                  const render::OuterTimes& outer) {
    Gathered g;
#if MC_HAVE_MPI
    const auto n = static_cast<std::size_t>(mSize);
    auto gatherDouble = [&](double v) {
        std::vector<double> all(n);
        MPI_Gather(&v, 1, MPI_DOUBLE, all.data(), 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
        return all;
    };
    auto gatherCount = [&](std::uint64_t v) {
        std::vector<std::uint64_t> all(n);
        MPI_Gather(&v, 1, MPI_UINT64_T, all.data(), 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
        return all;
    };
    g.renderSeconds = gatherDouble(stats.renderSeconds);
    g.compositeSeconds = gatherDouble(mComposite.seconds);
    g.bricksRendered = gatherCount(stats.bricksRendered);
    g.samples = gatherCount(stats.samples);
    g.domainBricks = gatherCount(mComposite.domainBricks);
    g.peakHost = gatherCount(stats.peakHostBytes);
    g.peakRss = gatherCount(stats.peakRssBytes);
    g.sent = gatherCount(mComposite.bytesSent);
    const std::string mine = render::statsJson(stats, outer);
    const int length = static_cast<int>(mine.size());
    std::vector<int> lengths(n), offsets(n, 0);
    MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    std::string all;
    if (mRank == 0) {
        std::partial_sum(lengths.begin(), lengths.end() - 1, offsets.begin() + 1);
        all.resize(static_cast<std::size_t>(offsets.back()) +
                   static_cast<std::size_t>(lengths.back()));
    }
    MPI_Gatherv(mine.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(), MPI_CHAR,
                0, MPI_COMM_WORLD);
    if (mRank == 0) {
        for (std::size_t r = 0; r < n; ++r)
            g.json.push_back(all.substr(static_cast<std::size_t>(offsets[r]),
                                        static_cast<std::size_t>(lengths[r])));
    }
#else
    (void)stats;
    (void)outer;
#endif
    return g;
}

namespace {
double slowestOverMean(const std::vector<double>& v) {
    const double mean =
        std::accumulate(v.begin(), v.end(), 0.0) / std::max<std::size_t>(1, v.size());
    return mean > 0.0 ? *std::max_element(v.begin(), v.end()) / mean : 1.0;
}
std::vector<double> asDoubles(const std::vector<std::uint64_t>& v) {
    return std::vector<double>(v.begin(), v.end());
}
// Keys of one process's statistics that are settings, not counts: the totals keep rank 0's.
bool settingKey(const std::string& key) {
    return key == "brick_size" || key == "halo_lo" || key == "halo_hi" ||
           key == "march_rays_per_item" || key == "local_bytes_per_group" || key == "halo_overhead";
}
}  // namespace

std::string Session::statsText(const render::RenderStats& stats, const render::OuterTimes& outer) {
    if (!active())
        return render::statsText(stats, outer);
    const Gathered g = gather(stats, outer);
    if (mRank != 0)
        return "";
    std::ostringstream out;
    out << render::statsText(stats, outer);
    char line[320];
    const double mib = 1048576.0;
    std::snprintf(line, sizeof line,
                  "mpi      %d ranks, compositing %.3f s (slowest rank), %.1f MiB sent a rank, "
                  "load imbalance %.2f (render seconds, slowest over mean), %.2f (bricks)\n",
                  mSize, *std::max_element(g.compositeSeconds.begin(), g.compositeSeconds.end()),
                  *std::max_element(g.sent.begin(), g.sent.end()) / mib,
                  slowestOverMean(g.renderSeconds), slowestOverMean(asDoubles(g.bricksRendered)));
    out << line;
    for (int r = 0; r < mSize; ++r) {
        const auto i = static_cast<std::size_t>(r);
        std::snprintf(line, sizeof line,
                      "rank %-3d %llu bricks in its domain, %llu rendered, %llu samples, render "
                      "%.3f s, compositing %.3f s, peak host %.1f MiB, peak RSS %.1f MiB\n",
                      r, static_cast<unsigned long long>(g.domainBricks[i]),
                      static_cast<unsigned long long>(g.bricksRendered[i]),
                      static_cast<unsigned long long>(g.samples[i]), g.renderSeconds[i],
                      g.compositeSeconds[i], g.peakHost[i] / mib, g.peakRss[i] / mib);
        out << line;
    }
    return out.str();
}

std::string Session::statsJson(const render::RenderStats& stats, const render::OuterTimes& outer) {
    if (!active())
        return render::statsJson(stats, outer);
    const Gathered g = gather(stats, outer);
    if (mRank != 0)
        return "";
    nlohmann::ordered_json ranks = nlohmann::ordered_json::array();
    for (const std::string& text : g.json)
        ranks.push_back(nlohmann::ordered_json::parse(text));
    // Totals under the keys of one process: counts and bytes summed over the ranks, seconds of
    // the slowest rank, settings and names as rank 0 has them.
    nlohmann::ordered_json total = ranks[0];
    for (auto it = total.begin(); it != total.end(); ++it) {
        const std::string& key = it.key();
        if (!it->is_number() || settingKey(key))
            continue;
        const bool seconds = key.size() > 8 && key.compare(key.size() - 8, 8, "_seconds") == 0;
        if (seconds) {
            double slowest = 0.0;
            for (const auto& r : ranks)
                slowest = std::max(slowest, r.value(key, 0.0));
            *it = slowest;
        } else if (it->is_number_integer()) {
            std::uint64_t sum = 0;
            for (const auto& r : ranks)
                sum += r.value(key, std::uint64_t{0});
            *it = sum;
        } else {
            double sum = 0.0;
            for (const auto& r : ranks)
                sum += r.value(key, 0.0);
            *it = sum;
        }
    }
    nlohmann::ordered_json mpi;
    mpi["ranks"] = mSize;
    mpi["composite_seconds"] =
        *std::max_element(g.compositeSeconds.begin(), g.compositeSeconds.end());
    mpi["composite_bytes_sent"] = std::accumulate(g.sent.begin(), g.sent.end(), std::uint64_t{0});
    mpi["composite_bytes_sent_per_rank"] = *std::max_element(g.sent.begin(), g.sent.end());
    mpi["load_imbalance"] = slowestOverMean(g.renderSeconds);
    mpi["load_imbalance_bricks"] = slowestOverMean(asDoubles(g.bricksRendered));
    for (int r = 0; r < mSize; ++r) {
        const auto i = static_cast<std::size_t>(r);
        ranks[i]["rank"] = r;
        ranks[i]["domain_bricks"] = g.domainBricks[i];
        ranks[i]["composite_seconds"] = g.compositeSeconds[i];
        ranks[i]["composite_bytes_sent"] = g.sent[i];
    }
    total["mpi"] = mpi;
    total["ranks"] = ranks;
    return total.dump(2) + "\n";
}

}  // namespace vdbmarch::distributed
