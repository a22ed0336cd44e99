#include "render/tuned_paths.h"

#include "base/errors.h"
#include "io/atomic_file.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace vdbmarch::render {

namespace {

constexpr const char* kHeader =
    "# vdbmarch: kernel paths measured by 'vdbmarch tune --store', read by 'vdbmarch render "
    "--path auto'.\n"
    "# path<TAB>platform<TAB>device<TAB>device version<TAB>program options<TAB>note\n";

// Tabs and line breaks would split an entry.
std::string field(std::string s) {
    std::replace_if(
        s.begin(), s.end(), [](char c) { return c == '\t' || c == '\n' || c == '\r'; }, ' ');
    return s;
}

std::vector<std::string> splitTabs(const std::string& line) {
    std::vector<std::string> parts;
    std::size_t start = 0;
    while (true) {
        const std::size_t tab = line.find('\t', start);
        parts.push_back(line.substr(start, tab - start));
        if (tab == std::string::npos)
            return parts;
        start = tab + 1;
    }
}

bool sameKey(const std::vector<std::string>& parts, const TunedPathKey& key) {
    return parts[1] == field(key.platform) && parts[2] == field(key.device) &&
           parts[3] == field(key.version) && parts[4] == field(key.options);
}

[[noreturn]] void corrupt(const std::string& file, int line, const std::string& why) {
    MC_THROW(InputError, "tuned paths file '", file, "' line ", line, ": ", why,
             "; delete the file (or set VDBMARCH_TUNED_PATHS to another file, or to nothing to "
             "use none) and run 'vdbmarch tune --store' again");
}

struct Entry {
    std::vector<std::string> parts;  ///< path, platform, device, version, options, note
    device::Path path;
};

// Every entry of the file (none when it does not exist); InputError on a line that is not one.
std::vector<Entry> readEntries(const std::string& file) {
    std::vector<Entry> entries;
    std::error_code ec;
    if (!std::filesystem::exists(file, ec))
        return entries;
    std::ifstream in(file);
    if (!in)
        MC_THROW(InputError, "tuned paths file '", file, "' cannot be read");
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
        ++number;
        if (line.empty() || line[0] == '#')
            continue;
        Entry e;
        e.parts = splitTabs(line);
        if (e.parts.size() != 6)
            corrupt(file, number,
                    "expected 6 tab-separated fields, found " + std::to_string(e.parts.size()));
        try {
            e.path = device::parsePath(e.parts[0]);
        } catch (const InputError&) {
            corrupt(file, number, "'" + e.parts[0] + "' is not a kernel path");
        }
        entries.push_back(std::move(e));
    }
    if (in.bad())
        MC_THROW(InputError, "tuned paths file '", file, "' cannot be read");
    return entries;
}

}  // namespace

TunedPathKey tunedPathKey(const device::DeviceInfo& info, const filters::FilterConfig& config) {
    return {info.platform, info.name, info.version, config.programOptions()};
}

std::optional<device::Path> lookupTunedPath(const std::string& file, const TunedPathKey& key) {
    const std::vector<Entry> entries = readEntries(file);
    const auto it = std::find_if(entries.begin(), entries.end(),
                                 [&](const Entry& e) { return sameKey(e.parts, key); });
    if (it == entries.end())
        return std::nullopt;
    return it->path;
}

void checkTunedPaths(const std::string& file) {
    readEntries(file);
}

void storeTunedPath(const std::string& file,
                    const TunedPathKey& key,
                    device::Path path,
                    const std::string& note) {
    std::vector<Entry> entries = readEntries(file);
    std::ostringstream text;
    text << kHeader;
    for (const Entry& e : entries) {
        if (sameKey(e.parts, key))
            continue;
        for (std::size_t i = 0; i < e.parts.size(); ++i)
            text << (i ? "\t" : "") << e.parts[i];
        text << "\n";
    }
    text << device::pathName(path) << "\t" << field(key.platform) << "\t" << field(key.device)
         << "\t" << field(key.version) << "\t" << field(key.options) << "\t" << field(note) << "\n";
    const std::filesystem::path folder = std::filesystem::path(file).parent_path();
    if (!folder.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(folder, ec);
        if (ec)
            MC_THROW(IoError, "cannot create the folder '", folder.string(), "' for '", file,
                     "': ", ec.message());
    }
    io::writeTextAtomically(file, text.str());
}

}  // namespace vdbmarch::render
