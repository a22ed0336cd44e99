// One worker runs the viewer's jobs one at a time (the device renders one frame at a time),
// clients in turn. Each client has at most one job waiting: a newer one takes the waiting one's
// place, so a drag never builds a backlog and the image follows the latest position.
#pragma once

#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace vdbmarch::viewer {

class FrameQueue {
  public:
    enum class Outcome {
        Done,        ///< the job ran (its exception, if any, is rethrown by run)
        Superseded,  ///< a newer job of the same client took its place before it started
        Stopped,     ///< the queue stopped before the job started
    };

    FrameQueue();
    ~FrameQueue();  ///< stops and joins the worker
    FrameQueue(const FrameQueue&) = delete;
    FrameQueue& operator=(const FrameQueue&) = delete;

    /// Queues `job` for `client` and waits until it ran, was superseded or the queue stopped.
    /// Rethrows what the job threw. Thread-safe; called from the server's handler threads.
    Outcome run(const std::string& client, std::function<void()> job);

    /// Stops taking jobs: waiting ones return Stopped, a running one completes.
    void stop();

    /// Jobs that ran, for tests and statistics.
    std::uint64_t completed() const;

  private:
    struct Entry;
    void work();

    mutable std::mutex mMutex;
    std::condition_variable mChanged;
    std::deque<std::shared_ptr<Entry>> mWaiting;  ///< at most one per client, oldest first
    bool mStopped = false;
    std::uint64_t mCompleted = 0;
    std::thread mWorker;
};

}  // namespace vdbmarch::viewer
