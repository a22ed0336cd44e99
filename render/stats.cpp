#include "render/stats.h"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <type_traits>

namespace vdbmarch::render {

namespace {

constexpr double kMib = 1048576.0;

std::string printed(const char* format, double value) {
    char text[64];
    std::snprintf(text, sizeof text, format, value);
    return text;
}

// The words --stats shows for RenderStats::pathSource.
std::string pathSourceWords(const std::string& source) {
    if (source == "option")
        return "--path";
    if (source == "tuned")
        return "auto: measured by tune --store";
    return "auto: device rule";
}

template <typename T>
std::string formatValue(const T& value, StatUnit unit, bool cell) {
    if constexpr (std::is_same_v<T, std::string>) {
        return unit == StatUnit::PathSource && !cell ? pathSourceWords(value) : value;
    } else {
        const double v = static_cast<double>(value);
        switch (unit) {
            case StatUnit::Seconds:
                return printed(cell ? "%.4f" : "%.3f s", v);
            case StatUnit::MibOrNone:
                if (value == 0)
                    return cell ? "-" : "none";
                [[fallthrough]];
            case StatUnit::Mib:
                return printed(cell ? "%.2f" : "%.1f MiB", v / kMib);
            case StatUnit::Bytes:
                return std::to_string(value) + (cell ? "" : " B");
            case StatUnit::Fraction:
                return printed(cell ? "%.1f" : "%.1f %%", 100.0 * v);
            case StatUnit::Name:
            case StatUnit::PathSource:
            case StatUnit::Count:
                break;
        }
        if constexpr (std::is_floating_point_v<T>)
            return printed("%g", v);
        else
            return std::to_string(value);
    }
}

template <typename T>
void mergeValue(T& total, const T& frame, StatMerge merge) {
    if constexpr (std::is_arithmetic_v<T>) {
        if (merge == StatMerge::Sum) {
            total += frame;
            return;
        }
        if (merge == StatMerge::Max) {
            total = std::max(total, frame);
            return;
        }
    }
    total = frame;
}

const char* lineLabel(StatLine line) {
    switch (line) {
        case StatLine::Device:
            return "device";
        case StatLine::Path:
            return "path";
        case StatLine::Time:
            return "time";
        case StatLine::Bricks:
            return "bricks";
        case StatLine::Pool:
            return "pool";
        case StatLine::Host:
            return "host";
        case StatLine::Work:
            return "work";
        case StatLine::Reads:
            return "reads";
    }
    return "?";
}

}  // namespace

void mergeStats(RenderStats& total, const RenderStats& frame) {
#define MC_STAT_MERGE_Frame(member, merge) mergeValue(total.member, frame.member, StatMerge::merge);
#define MC_STAT_MERGE_Outer(member, merge)
#define MC_STAT_MERGE(owner, type, member, init, key, unit, merge, ...) \
    MC_STAT_MERGE_##owner(member, merge)
    MC_RENDER_STATS(MC_STAT_MERGE)
#undef MC_STAT_MERGE
#undef MC_STAT_MERGE_Frame
#undef MC_STAT_MERGE_Outer
}

std::string formatStat(const RenderStats& stats, const OuterTimes& outer, Stat id, bool cell) {
    std::string text;
    visitStat(stats, outer, id,
              [&](const auto& value) { text = formatValue(value, statInfo(id).unit, cell); });
    return text;
}

std::string statsJson(const RenderStats& stats, const OuterTimes& outer) {
    nlohmann::ordered_json j;
    for (const StatInfo& info : kStats)
        visitStat(stats, outer, info.id, [&](const auto& value) { j[info.key] = value; });
    return j.dump(2) + "\n";
}

std::string statsText(const RenderStats& stats, const OuterTimes& outer) {
    std::string out;
    for (int line = 0; line <= static_cast<int>(StatLine::Reads); ++line) {
        std::string parts;
        for (const StatInfo& info : kStats) {
            if (static_cast<int>(info.line) != line)
                continue;
            const std::string value = formatStat(stats, outer, info.id, false);
            std::string part = info.text;
            const std::size_t slot = part.find("{}");
            if (slot != std::string::npos)
                part.replace(slot, 2, value);
            parts += part;
        }
        // The line's first part loses the separator that joins it to a part before it.
        const std::size_t start = parts.rfind(", ", 0) == 0 ? 2 : parts.rfind(' ', 0) == 0 ? 1 : 0;
        std::string label = lineLabel(static_cast<StatLine>(line));
        label.resize(std::max<std::size_t>(label.size() + 1, 9), ' ');
        out += label + parts.substr(start) + "\n";
    }
    return out;
}

}  // namespace vdbmarch::render
