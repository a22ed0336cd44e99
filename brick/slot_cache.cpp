#include "brick/slot_cache.h"

namespace vdbmarch::brick {

SlotCache::SlotCache(std::uint32_t slots) : mKeyOfSlot(slots), mPinnedBatch(slots, 0) {
    for (std::uint32_t s = slots; s-- > 0;)
        mFree.push_back(s);  // slot 0 is handed out first
}

std::optional<SlotCache::Lookup> SlotCache::acquire(const openvdb::Coord& key) {
    if (auto it = mSlotOfKey.find(key); it != mSlotOfKey.end()) {
        mLru.splice(mLru.begin(), mLru, it->second.lru);
        mPinnedBatch[it->second.slot] = mBatch;
        return Lookup{it->second.slot, true};
    }
    std::uint32_t slot;
    if (!mFree.empty()) {
        slot = mFree.back();
        mFree.pop_back();
    } else {
        // Pinned bricks were used most recently, so when the oldest is pinned, all are.
        if (mLru.empty())
            return std::nullopt;
        const openvdb::Coord victim = mLru.back();
        const std::uint32_t victimSlot = mSlotOfKey.at(victim).slot;
        if (mPinnedBatch[victimSlot] == mBatch)
            return std::nullopt;
        mLru.pop_back();
        mSlotOfKey.erase(victim);
        slot = victimSlot;
    }
    mLru.push_front(key);
    mSlotOfKey.emplace(key, Entry{slot, mLru.begin()});
    mKeyOfSlot[slot] = key;
    mPinnedBatch[slot] = mBatch;
    return Lookup{slot, false};
}

std::optional<std::uint32_t> SlotCache::find(const openvdb::Coord& key) const {
    const auto it = mSlotOfKey.find(key);
    if (it == mSlotOfKey.end())
        return std::nullopt;
    return it->second.slot;
}

void SlotCache::release(std::uint32_t slot) {
    if (slot >= mKeyOfSlot.size() || !mKeyOfSlot[slot])
        return;
    const auto it = mSlotOfKey.find(*mKeyOfSlot[slot]);
    mLru.erase(it->second.lru);
    mSlotOfKey.erase(it);
    mKeyOfSlot[slot].reset();
    mPinnedBatch[slot] = 0;
    mFree.push_back(slot);
}

void SlotCache::clear() {
    *this = SlotCache(capacity());
}

}  // namespace vdbmarch::brick
