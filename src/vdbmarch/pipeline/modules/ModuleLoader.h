#pragma once
/// @file ModuleLoader.h
/// vdbmarch's stages with heavy libraries live in modules it opens when a command needs
/// them (docs/architecture.md): the preview (OpenImageIO and OpenColorIO, some 260 shared
/// libraries) and the volume side (OpenVDB, whose loading alone costs a process ~50 ms).
/// A module is found beside the running executable, never by a compiled-in path, so an
/// install can move, and hands back one table whose first member is its ABI number.
#include <string>

namespace vdbmarch {

/// @brief `relative` under `<bin>/..` (an install under any prefix) or `<bin>` (the build
/// tree), where `<bin>` is the running executable's folder; "" when neither holds a file
/// this user can read. Then `problem`, if given, says which one is there but out of
/// reach ("'<path>' cannot be read: Permission denied"), or stays empty.
std::string besideExecutable(const char* relative, std::string* problem = nullptr);

/// @brief Opens the module at `relative` (besideExecutable) and returns the table its
/// `entry` function hands back, checked to carry ABI number `abi` as its first member.
/// Opened once: later calls return the same table (or throw the same error); the module
/// stays loaded for the process's life. Throws Error(Other) naming `what`
/// and the fix when the module is missing, cannot be loaded or is of another build.
const void* openModuleTable(const char* relative, const char* entry, const char* what, int abi);

}  // namespace vdbmarch
