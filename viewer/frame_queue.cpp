#include "viewer/frame_queue.h"

#include <algorithm>

namespace vdbmarch::viewer {

struct FrameQueue::Entry {
    std::string client;
    std::function<void()> job;
    bool finished = false;
    Outcome outcome = Outcome::Done;
    std::exception_ptr error;
};

FrameQueue::FrameQueue() : mWorker([this] { work(); }) {}

FrameQueue::~FrameQueue() {
    stop();
    mWorker.join();
}

FrameQueue::Outcome FrameQueue::run(const std::string& client, std::function<void()> job) {
    auto entry = std::make_shared<Entry>();
    entry->client = client;
    entry->job = std::move(job);
    std::unique_lock<std::mutex> lock(mMutex);
    if (mStopped)
        return Outcome::Stopped;
    auto same = std::find_if(mWaiting.begin(), mWaiting.end(),
                             [&](const auto& e) { return e->client == client; });
    if (same != mWaiting.end()) {
        // The newer job keeps the older one's turn: a client that moves its view every few
        // milliseconds neither loses its place nor pushes others back.
        (*same)->finished = true;
        (*same)->outcome = Outcome::Superseded;
        *same = entry;
    } else {
        mWaiting.push_back(entry);
    }
    mChanged.notify_all();
    mChanged.wait(lock, [&] { return entry->finished; });
    if (entry->error)
        std::rethrow_exception(entry->error);
    return entry->outcome;
}

void FrameQueue::stop() {
    std::lock_guard<std::mutex> lock(mMutex);
    mStopped = true;
    for (const auto& e : mWaiting) {
        e->finished = true;
        e->outcome = Outcome::Stopped;
    }
    mWaiting.clear();
    mChanged.notify_all();
}

std::uint64_t FrameQueue::completed() const {
    std::lock_guard<std::mutex> lock(mMutex);
    return mCompleted;
}

void FrameQueue::work() {
    std::unique_lock<std::mutex> lock(mMutex);
    while (true) {
        mChanged.wait(lock, [&] { return mStopped || !mWaiting.empty(); });
        if (mStopped)
            return;
        std::shared_ptr<Entry> entry = mWaiting.front();
        mWaiting.pop_front();
        lock.unlock();
        try {
            entry->job();
        } catch (...) {
            entry->error = std::current_exception();
        }
        entry->job = nullptr;  // what it captured is released here, not by the waiter
        lock.lock();
        ++mCompleted;
        entry->finished = true;
        entry->outcome = Outcome::Done;
        mChanged.notify_all();
    }
}

}  // namespace vdbmarch::viewer
