// SPDX-License-Identifier: Apache-2.0
#include "common/util/log.h"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace caustics::log {
namespace {

Level initial_threshold() {
    const char* env = std::getenv("CAUSTICS_LOG");
    if (env == nullptr) return Level::info;
    if (std::strcmp(env, "debug") == 0) return Level::debug;
    if (std::strcmp(env, "warn") == 0) return Level::warn;
    if (std::strcmp(env, "error") == 0) return Level::error;
    if (std::strcmp(env, "off") == 0) return Level::off;
    return Level::info;
}

std::atomic<Level>& threshold_storage() {
    static std::atomic<Level> level{initial_threshold()};
    return level;
}

const char* level_name(Level level) {
    switch (level) {
    case Level::debug: return "debug";
    case Level::info: return "info";
    case Level::warn: return "warning";
    case Level::error: return "error";
    case Level::off: return "off";
    }
    return "?";
}

}  // namespace

Level threshold() { return threshold_storage().load(std::memory_order_relaxed); }
void set_threshold(Level level) { threshold_storage().store(level, std::memory_order_relaxed); }

void write(Level level, std::string_view message) {
    if (level < threshold()) return;
    std::fprintf(stderr, "caustics: %s: %.*s\n", level_name(level),
                 static_cast<int>(message.size()), message.data());
}

}  // namespace caustics::log
