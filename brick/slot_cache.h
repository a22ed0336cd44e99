// Which brick sits in which slot of the device pool: a least-recently-used map from brick keys
// to a fixed number of slots. Host-only bookkeeping; the device buffer lives in device/.
//
// Slots used by the batch being assembled are pinned: a batch never evicts a brick it renders.
// Bricks of earlier batches may be evicted at once, because the device runs commands in order
// (an upload into a slot waits for the launches that read the slot before).
#pragma once

#include <openvdb/openvdb.h>

#include <cstdint>
#include <list>
#include <map>
#include <optional>
#include <vector>

namespace vdbmarch::brick {

class SlotCache {
  public:
    explicit SlotCache(std::uint32_t slots = 0);

    std::uint32_t capacity() const { return static_cast<std::uint32_t>(mKeyOfSlot.size()); }
    /// Slots that hold a brick.
    std::uint32_t used() const { return static_cast<std::uint32_t>(mSlotOfKey.size()); }

    /// Starts a batch: the slots pinned by the previous batch become evictable.
    void beginBatch() { ++mBatch; }

    struct Lookup {
        std::uint32_t slot = 0;
        bool resident = false;  ///< the slot already holds the brick's voxels
    };
    /// The slot of `key`, pinned for this batch. A brick not resident gets a free slot or
    /// the least recently used one not pinned; empty when every slot is pinned.
    std::optional<Lookup> acquire(const openvdb::Coord& key);
    /// The slot of `key` if it is resident (does not touch the LRU order).
    std::optional<std::uint32_t> find(const openvdb::Coord& key) const;
    /// Forgets a slot's brick (its upload was abandoned); the slot becomes free.
    void release(std::uint32_t slot);
    /// Forgets every brick.
    void clear();

  private:
    struct Entry {
        std::uint32_t slot;
        std::list<openvdb::Coord>::iterator lru;
    };
    std::map<openvdb::Coord, Entry> mSlotOfKey;
    std::list<openvdb::Coord> mLru;  // most recently used first
    std::vector<std::optional<openvdb::Coord>> mKeyOfSlot;
    std::vector<std::uint64_t> mPinnedBatch;  // batch that last acquired each slot
    std::vector<std::uint32_t> mFree;
    std::uint64_t mBatch = 1;
};

}  // namespace vdbmarch::brick
