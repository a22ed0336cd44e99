#include "device/raycaster.h"

#include "base/clock.h"
#include "base/errors.h"

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <string>
#include <string_view>

namespace vdbmarch::device {

const char* pathName(Path path) {
    switch (path) {
        case Path::Direct:
            return "direct";
        case Path::Lockstep:
            return "lockstep";
        case Path::March:
            return "march";
    }
    return "?";
}

Path parsePath(const std::string& name) {
    for (Path p : {Path::Direct, Path::Lockstep, Path::March}) {
        if (name == pathName(p))
            return p;
    }
    MC_THROW(InputError, "--path '", name,
             "' is not known (accepted: auto, direct, lockstep, march)");
}

namespace {

[[noreturn]] void rethrow(const cl::Error& e, const char* what, std::size_t bytes = 0) {
    if (e.err() == CL_MEM_OBJECT_ALLOCATION_FAILURE || e.err() == CL_OUT_OF_RESOURCES ||
        e.err() == CL_INVALID_BUFFER_SIZE || e.err() == CL_OUT_OF_HOST_MEMORY) {
        MC_THROW(DeviceError, what, ": the device is out of memory", bytes ? " for " : "",
                 bytes ? std::to_string(bytes >> 20) + " MiB" : std::string(), " (",
                 errorName(e.err()), ")");
    }
    MC_THROW(DeviceError, what, ": ", e.what(), " failed with ", errorName(e.err()));
}
}  // namespace

std::uint64_t frameDeviceBytes(int width, int height, int tile, std::size_t tfFloats) {
    const auto pixels = static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height);
    const auto tiles = static_cast<std::uint64_t>((width + tile - 1) / tile) *
                       static_cast<std::uint64_t>((height + tile - 1) / tile);
    return pixels * 8 * sizeof(float) + 2 * MC_COUNTER_SLOTS * sizeof(cl_uint) + tiles +
           tfFloats * sizeof(float) + sizeof(McFrame);
}

Raycaster::Raycaster(Context& context, ProgramCache& programs)
    : mContext(context), mPrograms(programs) {}

MarchCopies defaultMarchCopies(const DeviceInfo& info) {
    return info.localMemoryOnChip ? MarchCopies::Elements : MarchCopies::Rows;
}

int marchRaysPerItem(MarchCopies copies) {
    return copies == MarchCopies::Rows ? 64 : 1;
}

int acrossRaysWidth(const DeviceInfo& info) {
    int width = 4;
    while (width < 16 && static_cast<std::uint32_t>(width) * 2 <= info.nativeFloatWidth)
        width *= 2;
    return width;
}

bool outlineColdPaths(const DeviceInfo& info) {
    const char* given = std::getenv("VDBMARCH_OUTLINE_COLD");
    if (!given || !*given)
        return info.type == "cpu";
    const std::string value = given;
    if (value != "0" && value != "1")
        throw InputError("VDBMARCH_OUTLINE_COLD must be 0 or 1, not '" + value + "'");
    return value == "1";
}

const char* marchCopiesName(MarchCopies copies) {
    return copies == MarchCopies::Rows ? "rows" : "elements";
}

int registerCap(int programCap) {
    const char* given = std::getenv("VDBMARCH_REGISTER_CAP");
    if (!given || !*given)
        return programCap;
    const std::string_view value = given;
    int cap = -1;
    const auto [end, error] = std::from_chars(value.data(), value.data() + value.size(), cap);
    if (error != std::errc() || end != value.data() + value.size() || cap < 0 || cap > 255) {
        MC_THROW(InputError, "VDBMARCH_REGISTER_CAP must be a register count from 0 (no cap) to ",
                 "255, not '", value, "'");
    }
    return cap;
}

std::string programBuildOptions(const std::string& options,
                                int marchRaysPerItem,
                                MarchCopies copies,
                                int cap,
                                const DeviceInfo& info) {
    const bool rows = copies == MarchCopies::Rows;
    std::string full =
        options + " -D MC_MARCH_RAYS=" + std::to_string(marchRaysPerItem) +
        " -D MC_ROW_COPIES=" + (rows ? "1" : "0") +
        (rows ? " -D MC_ACROSS_WIDTH=" + std::to_string(acrossRaysWidth(info)) : "") +
        " -D MC_OUTLINE_COLD=" + (outlineColdPaths(info) ? "1" : "0");
    if (info.nvidiaCompilerOptions && !rows && cap > 0)
        full += " -cl-nv-maxrregcount=" + std::to_string(cap);
    return full;
}

void Raycaster::setProgram(const std::string& options,
                           int marchSlices,
                           int marchRaysPerItem,
                           MarchCopies copies,
                           int programRegisterCap) {
    // One build in flight at a time. A build that no launch awaited (its frame failed before
    // launching) is replaced, and what it threw with it.
    if (mPendingProgram.valid())
        mPendingProgram.wait();
    mMarchSlices = marchSlices;
    mMarchRays = marchRaysPerItem;
    std::string full = programBuildOptions(options, marchRaysPerItem, copies,
                                           registerCap(programRegisterCap), mContext.info());
    mPendingProgram = std::async(std::launch::async,
                                 [this, full = std::move(full)] { return &mPrograms.get(full); });
}

void Raycaster::awaitProgram() {
    if (!mPendingProgram.valid())
        return;
    cl::Program& program = *mPendingProgram.get();
    try {
        mKernels[static_cast<int>(Path::Direct)] = cl::Kernel(program, "mc_render_direct");
        mKernels[static_cast<int>(Path::Lockstep)] = cl::Kernel(program, "mc_render_lockstep");
        mKernels[static_cast<int>(Path::March)] = cl::Kernel(program, "mc_render_march");
        mStoppedKernel = cl::Kernel(program, "mc_stopped_tiles");
    } catch (const cl::Error& e) {
        rethrow(e, "creating the kernels");
    }
}

void Raycaster::beginFrame(const McFrame& frame, const std::vector<float>& tfTable) {
    mFrame = frame;
    mStats = RaycastStats{};
    mBricks = cl::Buffer();
    mLastLaunch = cl::Event();
    mWorkBuffers.clear();
    mKernelEvents.clear();
    mStaging.clear();
    const auto start = Clock::now();
    const std::size_t pixels = static_cast<std::size_t>(frame.width) * frame.height;
    mTilesX = (frame.width + frame.tile - 1) / frame.tile;
    mTilesY = (frame.height + frame.tile - 1) / frame.tile;
    try {
        cl::Context& ctx = mContext.context();
        mFrameBuffer = cl::Buffer(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, sizeof(McFrame),
                                  const_cast<McFrame*>(&frame));
        mTf = cl::Buffer(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                         tfTable.size() * sizeof(float), const_cast<float*>(tfTable.data()));
        // Two float4 a pixel (device/frame_shared.h: what they hold in each mode).
        mAccum = cl::Buffer(ctx, CL_MEM_READ_WRITE, pixels * 8 * sizeof(float));
        mContext.queue().enqueueFillBuffer(mAccum, 0.0f, 0, pixels * 8 * sizeof(float));
        mCounters = cl::Buffer(ctx, CL_MEM_READ_WRITE, 2 * MC_COUNTER_SLOTS * sizeof(cl_uint));
        mContext.queue().enqueueFillBuffer(mCounters, cl_uint(0), 0,
                                           2 * MC_COUNTER_SLOTS * sizeof(cl_uint));
        const std::size_t tiles =
            std::max<std::size_t>(static_cast<std::size_t>(mTilesX) * mTilesY, 1);
        mStopped = cl::Buffer(ctx, CL_MEM_READ_WRITE, tiles);
        mContext.queue().enqueueFillBuffer(mStopped, cl_uchar(0), 0, tiles);
    } catch (const cl::Error& e) {
        rethrow(e, "allocating the frame buffers", pixels * 32);
    }
    mStats.controlBytesUploaded += sizeof(McFrame) + tfTable.size() * sizeof(float);
    mStats.uploadSeconds += secondsSince(start);
}

bool Raycaster::ensurePool(std::uint32_t slots, std::size_t brickVoxels) {
    if (slots == mPoolSlots && brickVoxels == mBrickVoxels && mPool())
        return false;
    const std::size_t bytes = std::max<std::size_t>(slots * brickVoxels * sizeof(float), 4);
    mPool = cl::Buffer();
    mPoolSlots = 0;
    try {
        mPool = cl::Buffer(mContext.context(), CL_MEM_READ_ONLY, bytes);
    } catch (const cl::Error& e) {
        rethrow(e, "allocating the brick pool", bytes);
    }
    mPoolSlots = slots;
    mBrickVoxels = brickVoxels;
    return true;
}

namespace {
template <typename Pairs>
void eraseCompleted(Pairs& pairs) {
    pairs.erase(
        std::remove_if(pairs.begin(), pairs.end(),
                       [](auto& p) {
                           return !p.first() ||
                                  p.first.template getInfo<CL_EVENT_COMMAND_EXECUTION_STATUS>() ==
                                      CL_COMPLETE;
                       }),
        pairs.end());
}
}  // namespace

void Raycaster::dropFinished() {
    eraseCompleted(mStaging);
    eraseCompleted(mWorkBuffers);
}

std::uint64_t Raycaster::controlBytesInFlight() const {
    std::uint64_t bytes = 0;
    for (const auto& w : mWorkBuffers)
        bytes += w.second.getInfo<CL_MEM_SIZE>();
    return bytes;
}

void Raycaster::uploadBrick(std::uint32_t slot,
                            const std::shared_ptr<const std::vector<float>>& staging,
                            std::size_t offset) {
    MC_CHECK(slot < mPoolSlots && offset + mBrickVoxels <= staging->size());
    const auto start = Clock::now();
    const std::size_t bytes = mBrickVoxels * sizeof(float);
    try {
        cl::Event event;
        mContext.queue().enqueueWriteBuffer(mPool, CL_FALSE, slot * bytes, bytes,
                                            staging->data() + offset, nullptr, &event);
        mStaging.emplace_back(event, staging);
    } catch (const cl::Error& e) {
        rethrow(e, "uploading a brick", bytes);
    }
    mStats.brickBytesUploaded += bytes;
    mStats.uploadSeconds += secondsSince(start);
}

void Raycaster::fillBrick(std::uint32_t slot, float value) {
    MC_CHECK(slot < mPoolSlots);
    const auto start = Clock::now();
    const std::size_t bytes = mBrickVoxels * sizeof(float);
    try {
        mContext.queue().enqueueFillBuffer(mPool, value, slot * bytes, bytes);
    } catch (const cl::Error& e) {
        rethrow(e, "filling a constant brick's slot", bytes);
    }
    mStats.uploadSeconds += secondsSince(start);
}

void Raycaster::finishUploads() {
    try {
        for (auto& s : mStaging)
            s.first.wait();
    } catch (const cl::Error& e) {
        rethrow(e, "waiting for brick uploads");
    }
    mStaging.clear();
}

std::uint64_t Raycaster::stagingBytesInFlight() {
    try {
        dropFinished();
    } catch (const cl::Error& e) {
        rethrow(e, "waiting for brick uploads");
    }
    // A staging buffer holds several bricks: count each buffer once.
    std::vector<const std::vector<float>*> seen;
    std::uint64_t bytes = 0;
    for (const auto& s : mStaging) {
        if (std::find(seen.begin(), seen.end(), s.second.get()) != seen.end())
            continue;
        seen.push_back(s.second.get());
        bytes += s.second->size() * sizeof(float);
    }
    return bytes;
}

void Raycaster::setBrickDescs(const std::vector<McBrick>& descs) {
    // The blocking write below waits for everything queued before it. The previous batch's
    // launches are kernel time (in their events): wait for them first, outside the upload
    // timer, so that upload_seconds holds only the uploads.
    try {
        if (mLastLaunch())
            mLastLaunch.wait();
    } catch (const cl::Error& e) {
        rethrow(e, "waiting for the previous launches", 0);
    }
    const auto start = Clock::now();
    const std::size_t bytes = std::max<std::size_t>(descs.size() * sizeof(McBrick), 4);
    try {
        // A new table per batch; the previous one lives until the last launch that reads it.
        if (mBricks() && mLastLaunch())
            mWorkBuffers.emplace_back(mLastLaunch, mBricks);
        mLastLaunch = cl::Event();
        mBricks = cl::Buffer(mContext.context(), CL_MEM_READ_ONLY, bytes);
        if (!descs.empty()) {
            mContext.queue().enqueueWriteBuffer(mBricks, CL_TRUE, 0, descs.size() * sizeof(McBrick),
                                                descs.data());
        }
    } catch (const cl::Error& e) {
        rethrow(e, "uploading the brick descriptors", bytes);
    }
    mStats.controlBytesUploaded += descs.size() * sizeof(McBrick);
    mStats.uploadSeconds += secondsSince(start);
}

void Raycaster::enqueueStoppedTiles() {
    awaitProgram();
    try {
        mStoppedKernel.setArg(0, mAccum);
        mStoppedKernel.setArg(1, mFrameBuffer);
        mStoppedKernel.setArg(2, mTilesX);
        mStoppedKernel.setArg(3, mTilesY);
        mStoppedKernel.setArg(4, mStopped);
        const std::size_t n = static_cast<std::size_t>(mTilesX) * mTilesY;
        const std::size_t local = 64;
        cl::Event event;
        mContext.queue().enqueueNDRangeKernel(mStoppedKernel, cl::NullRange,
                                              cl::NDRange((n + local - 1) / local * local),
                                              cl::NDRange(local), nullptr, &event);
        mKernelEvents.push_back(event);
    } catch (const cl::Error& e) {
        rethrow(e, "launching the tile-flag kernel");
    }
    ++mStats.launches;
}

std::vector<std::uint8_t> Raycaster::readStoppedTiles() {
    std::vector<std::uint8_t> flags(static_cast<std::size_t>(mTilesX) * mTilesY);
    try {
        if (!flags.empty()) {
            // Timed by the device: the call itself also waits for the queued kernels.
            cl::Event event;
            mContext.queue().enqueueReadBuffer(mStopped, CL_TRUE, 0, flags.size(), flags.data(),
                                               nullptr, &event);
            addEventTime(event, mStats.readSeconds);
        }
    } catch (const cl::Error& e) {
        rethrow(e, "reading the tile flags");
    }
    return flags;
}

void Raycaster::launch(Path path, const std::vector<McWork>& work, int wFast, int wSlow) {
    if (work.empty())
        return;
    const std::size_t tileRays = static_cast<std::size_t>(mFrame.tile) * mFrame.tile;
    const auto raysPerItem = static_cast<std::size_t>(path == Path::March ? mMarchRays : 1);
    const std::size_t groupSize = (tileRays + raysPerItem - 1) / raysPerItem;
    awaitProgram();
    cl::Kernel& kernel = mKernels[static_cast<int>(path)];
    try {
        dropFinished();
        // Keep the queued work lists within the control budget: wait for the oldest. (That
        // wait is kernel time, already in the launches' events: not upload time.)
        const std::uint64_t bytes = work.size() * sizeof(McWork);
        while (mControlBudget > 0 && !mWorkBuffers.empty() &&
               controlBytesInFlight() + bytes > mControlBudget) {
            mWorkBuffers.front().first.wait();
            mWorkBuffers.erase(mWorkBuffers.begin());
        }
        const auto start = Clock::now();
        cl::Buffer workBuffer(mContext.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                              work.size() * sizeof(McWork), const_cast<McWork*>(work.data()));
        mStats.uploadSeconds += secondsSince(start);
        mStats.controlBytesUploaded += work.size() * sizeof(McWork);
        kernel.setArg(0, mPool);
        kernel.setArg(1, mBricks);
        kernel.setArg(2, workBuffer);
        kernel.setArg(3, mFrameBuffer);
        kernel.setArg(4, mTf);
        kernel.setArg(5, mAccum);
        kernel.setArg(6, mCounters);
        if (path == Path::March) {
            const std::size_t ring =
                static_cast<std::size_t>(mMarchSlices) * wFast * wSlow * sizeof(float);
            kernel.setArg(7, cl::Local(ring));
            kernel.setArg(8, wFast);
            kernel.setArg(9, wSlow);
            mStats.localBytesPerGroup = std::max<std::uint64_t>(mStats.localBytesPerGroup, ring);
        }
        cl::Event event;
        mContext.queue().enqueueNDRangeKernel(kernel, cl::NullRange,
                                              cl::NDRange(work.size() * groupSize),
                                              cl::NDRange(groupSize), nullptr, &event);
        mKernelEvents.push_back(event);
        mWorkBuffers.emplace_back(event, workBuffer);
        mLastLaunch = event;
    } catch (const cl::Error& e) {
        rethrow(e, "launching a kernel");
    }
    ++mStats.launches;
    mStats.workGroups += work.size();
}

void Raycaster::addEventTime(cl::Event& e, double& seconds) {
    const cl_ulong t0 = e.getProfilingInfo<CL_PROFILING_COMMAND_START>();
    const cl_ulong t1 = e.getProfilingInfo<CL_PROFILING_COMMAND_END>();
    seconds += static_cast<double>(t1 - t0) * 1e-9;
}

// Where device memory is host memory the buffer is mapped, not copied, and its two halves are
// split off on two threads at once: most of the cost is the first touch of each new vector's
// pages, which one thread would pay for both.
void Raycaster::readAccumulatorsMapped(std::size_t pixels,
                                       std::vector<float>& out,
                                       std::vector<float>* aux) {
    cl::CommandQueue& queue = mContext.queue();
    const std::size_t bytes = pixels * 8 * sizeof(float);
    auto* mapped =
        static_cast<float*>(queue.enqueueMapBuffer(mAccum, CL_TRUE, CL_MAP_READ, 0, bytes));
    const auto half = [&](std::vector<float>& to, std::size_t offset) {
        to.resize(pixels * 4);
        for (std::size_t i = 0; i < pixels; ++i)
            std::copy_n(mapped + 8 * i + offset, 4, &to[4 * i]);
    };
    // Unmapped whatever the copies did; the queue is in order, so finish()'s blocking read of
    // the counters comes after the unmap.
    try {
        tbb::parallel_invoke([&] { half(out, 0); },
                             [&] {
                                 if (aux)
                                     half(*aux, 4);
                             });
    } catch (...) {
        queue.enqueueUnmapMemObject(mAccum, mapped);
        throw;
    }
    queue.enqueueUnmapMemObject(mAccum, mapped);
}

// Elsewhere in pieces, so that the host never holds a second copy of the whole accumulator
// buffer beside the two halves it is split into.
void Raycaster::readAccumulatorsInPieces(std::size_t pixels,
                                         std::vector<float>& out,
                                         std::vector<float>* aux) {
    out.assign(pixels * 4, 0.0f);
    if (aux)
        aux->assign(pixels * 4, 0.0f);
    std::vector<float> piece(std::min(pixels, kReadbackPixels) * 8);
    for (std::size_t first = 0; first < pixels; first += kReadbackPixels) {
        const std::size_t n = std::min(kReadbackPixels, pixels - first);
        mContext.queue().enqueueReadBuffer(mAccum, CL_TRUE, first * 8 * sizeof(float),
                                           n * 8 * sizeof(float), piece.data());
        for (std::size_t i = 0; i < n; ++i) {
            std::copy_n(&piece[8 * i], 4, &out[4 * (first + i)]);
            if (aux)
                std::copy_n(&piece[8 * i + 4], 4, &(*aux)[4 * (first + i)]);
        }
    }
}

// The halves are returned as the kernels left them: dvr's compensation (aux[0]) is below the
// last bit of tau (acc[3]), and folding it in would change nothing visible.
std::vector<float> Raycaster::finish(std::vector<float>* aux) {
    const std::size_t pixels = static_cast<std::size_t>(mFrame.width) * mFrame.height;
    std::vector<float> out;
    try {
        mContext.queue().finish();
        for (cl::Event& e : mKernelEvents)
            addEventTime(e, mStats.kernelSeconds);
        const auto start = Clock::now();
        // Allocated once the kernels are done: a pool released before finish() is free by now.
        if (mContext.info().hostUnifiedMemory)
            readAccumulatorsMapped(pixels, out, aux);
        else
            readAccumulatorsInPieces(pixels, out, aux);
        std::vector<cl_uint> counters(2 * MC_COUNTER_SLOTS);
        mContext.queue().enqueueReadBuffer(mCounters, CL_TRUE, 0, counters.size() * sizeof(cl_uint),
                                           counters.data());
        mSamples = 0;
        mReads = 0;
        for (int i = 0; i < MC_COUNTER_SLOTS; ++i) {
            mSamples += counters[i];
            mReads += counters[MC_COUNTER_SLOTS + i];
        }
        mStats.readSeconds += secondsSince(start);
    } catch (const cl::Error& e) {
        rethrow(e, "finishing the frame");
    }
    mWorkBuffers.clear();
    mKernelEvents.clear();
    mStaging.clear();
    mBricks = cl::Buffer();
    mLastLaunch = cl::Event();
    // The frame's buffers: beginFrame makes new ones, and where device memory is host memory
    // they would otherwise stay in RAM while the image is converted and written.
    mAccum = cl::Buffer();
    mCounters = cl::Buffer();
    mStopped = cl::Buffer();
    mTf = cl::Buffer();
    mFrameBuffer = cl::Buffer();
    return out;
}

void Raycaster::releasePool() {
    mPool = cl::Buffer();
    mPoolSlots = 0;
    mBrickVoxels = 0;
}

}  // namespace vdbmarch::device
