// Sort-last rendering over MPI: the processes of `mpirun -n N vdbmarch render ...` each render
// the bricks of their k-d tree domain (distributed/kd_tree.h) into partial accumulators, which
// are composited in the frame's visibility order (distributed/composite.h) by an MPI reduction
// onto rank 0, the only one that writes. Without MPI, or with one process, the session is
// inactive and makes no MPI call: the program is what it is without this folder.
#pragma once

#include "io/grid_source.h"
#include "io/image.h"
#include "render/renderer.h"
#include "render/stats.h"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vdbmarch::distributed {

/// What a frame's compositing did, on the rank that measured it.
struct CompositeStats {
    double seconds = 0.0;         ///< the reduction, from its start on this rank to its end
    std::uint64_t bytesSent = 0;  ///< this rank's partial image (what a reduction sends at least)
    std::uint64_t domainBricks = 0;  ///< bricks of the topology in this rank's domain
};

/// The device selector of a rank: `selector` where given; else, with several GPUs among
/// `deviceTypes` (device::DeviceInfo::type of each listed device, in order), the index of the
/// GPU of node-local rank `localRank`, round robin; else "" (the default device).
std::string rankDeviceSelector(const std::string& selector,
                               const std::vector<std::string>& deviceTypes,
                               int localRank);

class Session {
  public:
    /// The process's session: joins the MPI job when the process was started by mpirun with
    /// more than one process (Open MPI's OMPI_COMM_WORLD_SIZE, or PMI_SIZE), else inactive.
    static Session& get();
    ~Session();
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;

    bool active() const { return mSize > 1; }
    int rank() const { return mRank; }
    int size() const { return mSize; }
    /// Whether this process writes images and prints: rank 0 (or the only process).
    bool writes() const { return mRank == 0; }

    /// Runs `fn` on every process. When it throws on any, every process throws the error of
    /// the lowest rank that failed (same type and message, the rank named): no process is left
    /// waiting for the others. Inactive: runs `fn`.
    void collective(const std::function<void()>& fn);

    /// The OpenCL device selector of this process: `selector` where given; with several GPUs
    /// and no selector, the GPU of the node-local rank (round robin).
    std::string deviceSelector(const std::string& selector) const;

    /// One frame. Inactive: renderer.render. Active: every process renders its domain's bricks
    /// and the partials are composited onto rank 0, which returns the frame's image; the other
    /// ranks return an empty image. Collective: call on every process; a failure on any throws
    /// on all (as collective).
    io::Image render(render::Renderer& renderer,
                     io::GridSource& source,
                     const render::RenderSettings& settings,
                     render::RenderStats& stats,
                     const render::ProgressCallback& progress);

    /// The statistics of the last frame: render::statsText / statsJson of this process when
    /// inactive; active, on rank 0, those of rank 0 followed by every rank's and the totals
    /// (JSON: the totals at the top level with the keys of one process, "ranks" with each
    /// rank's, "mpi" with the compositing and the load imbalance); "" on the other ranks.
    /// Collective.
    std::string statsText(const render::RenderStats& stats, const render::OuterTimes& outer);
    std::string statsJson(const render::RenderStats& stats, const render::OuterTimes& outer);

  private:
    Session();
    struct Gathered;
    Gathered gather(const render::RenderStats& stats, const render::OuterTimes& outer);

    int mRank = 0, mSize = 1, mLocalRank = 0;
    CompositeStats mComposite;
    /// A transfer preset's range over a delayed-loading source, read by the ranks in parts.
    std::optional<std::pair<double, double>> mRange;
    std::uint64_t mRangeSource = 0;
};

/// Where a command's error message goes: std::cerr on rank 0 (or the only process), nowhere
/// on the other ranks, which fail with the same error (Session::collective).
std::ostream& errorStream();

}  // namespace vdbmarch::distributed
