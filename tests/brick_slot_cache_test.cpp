// The LRU bookkeeping of the device brick pool.
#include "brick/slot_cache.h"

#include <gtest/gtest.h>

#include <set>

using openvdb::Coord;
using vdbmarch::brick::SlotCache;

TEST(SlotCache, HandsOutEverySlotOnceThenEvictsTheLeastRecentlyUsed) {
    SlotCache cache(3);
    std::set<std::uint32_t> slots;
    for (int i = 0; i < 3; ++i) {
        cache.beginBatch();
        const auto l = cache.acquire(Coord(i, 0, 0));
        ASSERT_TRUE(l);
        EXPECT_FALSE(l->resident);
        slots.insert(l->slot);
    }
    EXPECT_EQ(slots, (std::set<std::uint32_t>{0, 1, 2}));
    EXPECT_EQ(cache.used(), 3u);
    // Touch brick 0: brick 1 is now the least recently used and makes room for brick 3.
    cache.beginBatch();
    const auto again = cache.acquire(Coord(0, 0, 0));
    ASSERT_TRUE(again);
    EXPECT_TRUE(again->resident);
    const std::uint32_t slotOf1 = *cache.find(Coord(1, 0, 0));
    cache.beginBatch();
    const auto fresh = cache.acquire(Coord(3, 0, 0));
    ASSERT_TRUE(fresh);
    EXPECT_FALSE(fresh->resident);
    EXPECT_EQ(fresh->slot, slotOf1);
    EXPECT_FALSE(cache.find(Coord(1, 0, 0)));
    EXPECT_TRUE(cache.find(Coord(0, 0, 0)));
    EXPECT_TRUE(cache.find(Coord(2, 0, 0)));
}

TEST(SlotCache, NeverEvictsABrickOfTheCurrentBatch) {
    SlotCache cache(2);
    cache.beginBatch();
    ASSERT_TRUE(cache.acquire(Coord(0, 0, 0)));
    ASSERT_TRUE(cache.acquire(Coord(1, 0, 0)));
    EXPECT_FALSE(cache.acquire(Coord(2, 0, 0))) << "both slots are pinned by this batch";
    // The next batch may evict them.
    cache.beginBatch();
    const auto l = cache.acquire(Coord(2, 0, 0));
    ASSERT_TRUE(l);
    EXPECT_FALSE(l->resident);
    EXPECT_EQ(cache.used(), 2u);
}

TEST(SlotCache, ReleaseFreesTheSlotAndClearForgetsEverything) {
    SlotCache cache(2);
    cache.beginBatch();
    const auto a = cache.acquire(Coord(5, 5, 5));
    ASSERT_TRUE(a);
    cache.release(a->slot);
    EXPECT_FALSE(cache.find(Coord(5, 5, 5)));
    EXPECT_EQ(cache.used(), 0u);
    ASSERT_TRUE(cache.acquire(Coord(6, 6, 6)));
    cache.clear();
    EXPECT_EQ(cache.used(), 0u);
    EXPECT_EQ(cache.capacity(), 2u);
    EXPECT_FALSE(cache.find(Coord(6, 6, 6)));
}
