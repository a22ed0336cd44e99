#include "device/raycaster.h"

#include "io/errors.h"

#include <chrono>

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
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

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

Raycaster::Raycaster(Context& context, ProgramCache& programs)
    : mContext(context), mPrograms(programs) {}

void Raycaster::setProgram(const std::string& options, int taps) {
    mTaps = taps;
    cl::Program& program = mPrograms.get(options);
    try {
        mKernels[static_cast<int>(Path::Direct)] = cl::Kernel(program, "mc_render_direct");
        mKernels[static_cast<int>(Path::Lockstep)] = cl::Kernel(program, "mc_render_lockstep");
        mKernels[static_cast<int>(Path::March)] = cl::Kernel(program, "mc_render_march");
    } catch (const cl::Error& e) {
        rethrow(e, "creating the kernels");
    }
}

void Raycaster::beginFrame(const McFrame& frame, const std::vector<float>& tfTable) {
    mFrame = frame;
    mStats = RaycastStats{};
    mWorkBuffers.clear();
    mKernelEvents.clear();
    const auto start = Clock::now();
    const std::size_t pixels = static_cast<std::size_t>(frame.width) * frame.height;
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
    } catch (const cl::Error& e) {
        rethrow(e, "allocating the frame buffers", pixels * 32);
    }
    mStats.bytesUploaded += sizeof(McFrame) + tfTable.size() * sizeof(float);
    mStats.uploadSeconds += secondsSince(start);
}

void Raycaster::setBricks(const std::vector<McBrick>& descs,
                          const float* voxels,
                          std::size_t count,
                          std::size_t brickVoxels) {
    const auto start = Clock::now();
    const std::size_t bytes = std::max<std::size_t>(count * brickVoxels * sizeof(float), 4);
    try {
        cl::Context& ctx = mContext.context();
        mPool = cl::Buffer(ctx, CL_MEM_READ_ONLY, bytes);
        if (count > 0) {
            mContext.queue().enqueueWriteBuffer(mPool, CL_TRUE, 0, count * brickVoxels * 4, voxels);
        }
        const std::size_t descBytes = std::max<std::size_t>(descs.size() * sizeof(McBrick), 4);
        mBricks = cl::Buffer(ctx, CL_MEM_READ_ONLY, descBytes);
        if (!descs.empty()) {
            mContext.queue().enqueueWriteBuffer(mBricks, CL_TRUE, 0, descs.size() * sizeof(McBrick),
                                                descs.data());
        }
    } catch (const cl::Error& e) {
        rethrow(e, "uploading the bricks", bytes);
    }
    mStats.bytesUploaded += count * brickVoxels * 4 + descs.size() * sizeof(McBrick);
    mStats.uploadSeconds += secondsSince(start);
}

void Raycaster::launch(Path path, const std::vector<McWork>& work, int wFast, int wSlow) {
    if (work.empty())
        return;
    const std::size_t groupSize = static_cast<std::size_t>(mFrame.tile) * mFrame.tile;
    cl::Kernel& kernel = mKernels[static_cast<int>(path)];
    try {
        const auto start = Clock::now();
        cl::Buffer workBuffer(mContext.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                              work.size() * sizeof(McWork), const_cast<McWork*>(work.data()));
        mStats.uploadSeconds += secondsSince(start);
        mStats.bytesUploaded += work.size() * sizeof(McWork);
        kernel.setArg(0, mPool);
        kernel.setArg(1, mBricks);
        kernel.setArg(2, workBuffer);
        kernel.setArg(3, mFrameBuffer);
        kernel.setArg(4, mTf);
        kernel.setArg(5, mAccum);
        kernel.setArg(6, mCounters);
        if (path == Path::March) {
            const std::size_t ring =
                static_cast<std::size_t>(mTaps) * wFast * wSlow * sizeof(float);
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
        mWorkBuffers.push_back(workBuffer);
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

std::vector<float> Raycaster::finish(std::vector<float>* aux) {
    const std::size_t pixels = static_cast<std::size_t>(mFrame.width) * mFrame.height;
    std::vector<float> both(pixels * 8), out(pixels * 4);
    try {
        mContext.queue().finish();
        for (cl::Event& e : mKernelEvents)
            addEventTime(e, mStats.kernelSeconds);
        const auto start = Clock::now();
        mContext.queue().enqueueReadBuffer(mAccum, CL_TRUE, 0, both.size() * sizeof(float),
                                           both.data());
        for (std::size_t i = 0; i < pixels; ++i) {
            // The compensation is below tau's last bit: folding it in changes nothing visible.
            std::copy_n(&both[8 * i], 4, &out[4 * i]);
        }
        if (aux) {
            aux->resize(pixels * 4);
            for (std::size_t i = 0; i < pixels; ++i)
                std::copy_n(&both[8 * i + 4], 4, &(*aux)[4 * i]);
        }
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
    return out;
}

}  // namespace vdbmarch::device
