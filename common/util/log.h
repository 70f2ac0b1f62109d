// SPDX-License-Identifier: Apache-2.0
// Minimal leveled logging to stderr for the common library. Service code may route these
// through spdlog later; common/ stays free of heavy headers.
#pragma once

#include <string_view>

namespace caustics::log {

enum class Level { debug = 0, info = 1, warn = 2, error = 3, off = 4 };

// Messages below this level are dropped. Default: info (CAUSTICS_LOG=debug|warn|... overrides).
Level threshold();
void set_threshold(Level level);

// Writes "caustics: <level>: <message>\n" to stderr when level >= threshold().
void write(Level level, std::string_view message);

inline void debug(std::string_view m) { write(Level::debug, m); }
inline void info(std::string_view m) { write(Level::info, m); }
inline void warn(std::string_view m) { write(Level::warn, m); }
inline void error(std::string_view m) { write(Level::error, m); }

}  // namespace caustics::log
