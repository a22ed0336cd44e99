// The viewer's frame queue (viewer/frame_queue.h): one job at a time, clients in turn, and a
// client's newer job takes its waiting one's place.
#include "viewer/frame_queue.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <stdexcept>
#include <thread>
#include <vector>

using vdbmarch::viewer::FrameQueue;
using namespace std::chrono_literals;

namespace {

// A job that runs until released, so that the others queue behind it.
struct Gate {
    std::promise<void> started, release;
    std::shared_future<void> released = release.get_future().share();
    void operator()() {
        started.set_value();
        released.wait();
    }
};

// Gives a submitting thread time to queue its job behind the running one (the queue offers no
// count of its waiting jobs).
void settle() {
    std::this_thread::sleep_for(50ms);
}

}  // namespace

TEST(ViewerQueue, ANewerJobOfAClientSupersedesItsWaitingOne) {
    FrameQueue q;
    Gate gate;
    auto blocker = std::async(std::launch::async, [&] { return q.run("a", std::ref(gate)); });
    gate.started.get_future().wait();
    std::vector<int> ran;
    auto older =
        std::async(std::launch::async, [&] { return q.run("b", [&] { ran.push_back(1); }); });
    settle();
    auto newer =
        std::async(std::launch::async, [&] { return q.run("b", [&] { ran.push_back(2); }); });
    EXPECT_EQ(older.get(), FrameQueue::Outcome::Superseded);  // at once, not after the render
    gate.release.set_value();
    EXPECT_EQ(newer.get(), FrameQueue::Outcome::Done);
    EXPECT_EQ(blocker.get(), FrameQueue::Outcome::Done);
    EXPECT_EQ(ran, std::vector<int>{2});
    EXPECT_EQ(q.completed(), 2u);
}

TEST(ViewerQueue, OneJobAtATimeAndClientsInTurn) {
    FrameQueue q;
    Gate gate;
    auto blocker = std::async(std::launch::async, [&] { return q.run("a", std::ref(gate)); });
    gate.started.get_future().wait();
    std::atomic<int> running{0}, most{0};
    std::vector<std::string> order;
    std::mutex orderMutex;
    std::vector<std::future<FrameQueue::Outcome>> waiting;
    for (const char* client : {"b", "c", "d"}) {
        waiting.push_back(std::async(std::launch::async, [&, client] {
            return q.run(client, [&, client] {
                most = std::max(most.load(), ++running);
                std::this_thread::sleep_for(5ms);
                {
                    std::lock_guard<std::mutex> lock(orderMutex);
                    order.push_back(client);
                }
                --running;
            });
        }));
        settle();
    }
    gate.release.set_value();
    for (auto& w : waiting)
        EXPECT_EQ(w.get(), FrameQueue::Outcome::Done);
    blocker.get();
    EXPECT_EQ(most.load(), 1);
    EXPECT_EQ(order, (std::vector<std::string>{"b", "c", "d"}));
}

TEST(ViewerQueue, AJobsExceptionReachesItsCaller) {
    FrameQueue q;
    EXPECT_THROW(q.run("a", [] { throw std::runtime_error("bad frame"); }), std::runtime_error);
    EXPECT_EQ(q.run("a", [] {}), FrameQueue::Outcome::Done);  // the worker lives on
}

TEST(ViewerQueue, StopReleasesTheWaitingAndRefusesNewJobs) {
    FrameQueue q;
    Gate gate;
    auto blocker = std::async(std::launch::async, [&] { return q.run("a", std::ref(gate)); });
    gate.started.get_future().wait();
    bool ran = false;
    auto waiting = std::async(std::launch::async, [&] { return q.run("b", [&] { ran = true; }); });
    settle();
    q.stop();
    EXPECT_EQ(waiting.get(), FrameQueue::Outcome::Stopped);
    gate.release.set_value();
    EXPECT_EQ(blocker.get(), FrameQueue::Outcome::Done);  // the running job completes
    EXPECT_EQ(q.run("c", [] {}), FrameQueue::Outcome::Stopped);
    EXPECT_FALSE(ran);
}
