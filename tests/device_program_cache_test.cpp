// The program binary cache's entries, on the host: what identifies a program, and that a
// damaged, truncated or foreign entry is never taken for a binary.
#include "device/program.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

using namespace vdbmarch;

namespace {
device::DeviceInfo someDevice() {
    device::DeviceInfo d;
    d.platform = "Portable Computing Language";
    d.platformVersion = "OpenCL 3.0 PoCL 3.1";
    d.name = "cpu-haswell-AMD EPYC";
    d.version = "OpenCL 3.0 PoCL HSTR: cpu-x86_64";
    d.driverVersion = "3.1";
    return d;
}

// A binary with every byte value, NULs and newlines included.
std::string someBinary() {
    std::string b;
    for (int i = 0; i < 1000; ++i)
        b.push_back(static_cast<char>((i * 37) & 0xff));
    return b;
}
}  // namespace

TEST(ProgramCacheEntry, RoundTrips) {
    const std::string id = device::programIdentity(someDevice(), "-D A=1", "kernel void k() {}");
    const std::string entry = device::encodeProgramEntry(id, someBinary());
    const auto decoded = device::decodeProgramEntry(entry, id);
    ASSERT_TRUE(decoded.has_value());
    EXPECT_EQ(*decoded, someBinary());
}

TEST(ProgramCacheEntry, IdentityNamesEveryPart) {
    const device::DeviceInfo base = someDevice();
    const std::string options = "-D A=1", source = "kernel void k() {}";
    std::set<std::string> ids{device::programIdentity(base, options, source)};
    std::set<std::string> names{device::programEntryName(*ids.begin())};
    auto add = [&](const device::DeviceInfo& d, const std::string& o, const std::string& s) {
        const std::string id = device::programIdentity(d, o, s);
        EXPECT_TRUE(ids.insert(id).second) << id;
        EXPECT_TRUE(names.insert(device::programEntryName(id)).second) << id;
    };
    for (std::string device::DeviceInfo::*field :
         {&device::DeviceInfo::platform, &device::DeviceInfo::platformVersion,
          &device::DeviceInfo::name, &device::DeviceInfo::version,
          &device::DeviceInfo::driverVersion}) {
        device::DeviceInfo d = base;
        d.*field += "x";
        add(d, options, source);
    }
    add(base, options + " -D B=2", source);
    add(base, options, source + " ");
    // The same parts, the same identity.
    EXPECT_EQ(device::programIdentity(base, options, source),
              device::programIdentity(someDevice(), options, source));
}

TEST(ProgramCacheEntry, ForeignEntryIsRejected) {
    const std::string mine = device::programIdentity(someDevice(), "-D A=1", "src");
    const std::string other = device::programIdentity(someDevice(), "-D A=2", "src");
    const std::string entry = device::encodeProgramEntry(other, someBinary());
    EXPECT_FALSE(device::decodeProgramEntry(entry, mine).has_value());
    // An identity that is a prefix of the stored one is foreign too.
    EXPECT_FALSE(device::decodeProgramEntry(device::encodeProgramEntry(mine + "more", "x"), mine)
                     .has_value());
}

TEST(ProgramCacheEntry, EveryDamagedByteIsRejected) {
    const std::string id = device::programIdentity(someDevice(), "-D A=1", "src");
    const std::string entry = device::encodeProgramEntry(id, someBinary());
    for (std::size_t i = 0; i < entry.size(); ++i) {
        std::string damaged = entry;
        damaged[i] = static_cast<char>(damaged[i] ^ 0x5a);
        EXPECT_FALSE(device::decodeProgramEntry(damaged, id).has_value()) << "byte " << i;
    }
}

TEST(ProgramCacheEntry, TruncatedOrExtendedEntryIsRejected) {
    const std::string id = device::programIdentity(someDevice(), "-D A=1", "src");
    const std::string entry = device::encodeProgramEntry(id, someBinary());
    for (std::size_t n = 0; n < entry.size(); n += 7)
        EXPECT_FALSE(device::decodeProgramEntry(entry.substr(0, n), id).has_value()) << n;
    EXPECT_FALSE(device::decodeProgramEntry(entry.substr(0, entry.size() - 1), id).has_value());
    EXPECT_FALSE(device::decodeProgramEntry(entry + "x", id).has_value());
    EXPECT_FALSE(device::decodeProgramEntry("", id).has_value());
    EXPECT_FALSE(device::decodeProgramEntry(device::encodeProgramEntry(id, ""), id).has_value());
}
