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

/// @brief `text` folded onto one line and cut to `maxChars` (library messages can hold
/// newlines or, from a corrupt file, megabytes of garbage).
inline std::string singleLine(std::string text, std::size_t maxChars = 300) {
    for (char& c : text)
        if (c == '\n' || c == '\r' || c == '\t') c = ' ';
        else if (static_cast<unsigned char>(c) < 0x20) c = '?';
    while (!text.empty() && text.back() == ' ') text.pop_back();
    if (text.size() > maxChars) text = text.substr(0, maxChars) + "...";
    return text;
}

inline Error usageError(const std::string& m) { return Error(ErrorKind::Usage, m); }
inline Error inputError(const std::string& m) { return Error(ErrorKind::Input, m); }
inline Error outputError(const std::string& m) { return Error(ErrorKind::Output, m); }

}  // namespace vdbmarch
