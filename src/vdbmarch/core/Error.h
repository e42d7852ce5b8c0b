#pragma once
/// @file Error.h
/// Errors are values with context; the CLI turns their kind into an exit code.
#include <stdexcept>
#include <string>

namespace vdbmarch {

/// @brief Error categories, each with its documented process exit code.
enum class ErrorKind : int {
    Other = 1,   ///< anything else
    Usage = 2,   ///< bad flag, bad scene file, bad value
    Input = 3,   ///< missing, unreadable, corrupt or unsuitable .vdb
    Output = 4,  ///< an output could not be written
};

/// @brief A one-line, human-readable error carrying its category.
class Error : public std::runtime_error {
public:
    Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), mKind(kind) {}
    ErrorKind kind() const { return mKind; }
    int exitCode() const { return static_cast<int>(mKind); }

private:
    ErrorKind mKind;
};

inline Error usageError(const std::string& m) { return Error(ErrorKind::Usage, m); }
inline Error inputError(const std::string& m) { return Error(ErrorKind::Input, m); }
inline Error outputError(const std::string& m) { return Error(ErrorKind::Output, m); }

}  // namespace vdbmarch
