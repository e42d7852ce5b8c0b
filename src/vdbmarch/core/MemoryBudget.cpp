#include "vdbmarch/core/MemoryBudget.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>

#include <fmt/format.h>

#include "vdbmarch/core/Error.h"

namespace vdbmarch {
namespace {

std::uint64_t physicalMemory() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGE_SIZE);
    return pages > 0 && size > 0 ? std::uint64_t(pages) * std::uint64_t(size) : (std::uint64_t(8) << 30);
}

std::uint64_t addressSpaceLimit() {
    struct rlimit r {};
    if (::getrlimit(RLIMIT_AS, &r) != 0 || r.rlim_cur == RLIM_INFINITY) return UINT64_MAX;
    return std::uint64_t(r.rlim_cur);
}

/// "123", "512M", "8G": digits, then at most one binary suffix; no sign, no fraction.
bool parseSize(const std::string& text, std::uint64_t& out) {
    std::size_t digits = 0;
    while (digits < text.size() && std::isdigit(static_cast<unsigned char>(text[digits]))) ++digits;
    if (digits == 0 || digits > 19 || text.size() > digits + 1) return false;
    int shift = 0;
    if (text.size() == digits + 1) {
        switch (std::toupper(static_cast<unsigned char>(text.back()))) {
            case 'K': shift = 10; break;
            case 'M': shift = 20; break;
            case 'G': shift = 30; break;
            case 'T': shift = 40; break;
            default: return false;
        }
    }
    errno = 0;
    const unsigned long long v = std::strtoull(text.substr(0, digits).c_str(), nullptr, 10);
    if (errno == ERANGE || v == 0 || v > (UINT64_MAX >> shift)) return false;
    out = std::uint64_t(v) << shift;
    return true;
}

}  // namespace

std::uint64_t memoryBudgetBytes() {
    if (const char* env = std::getenv(kMemoryBudgetEnv); env && *env) {
        std::uint64_t bytes = 0;
        if (!parseSize(env, bytes))
            throw usageError(fmt::format("{}='{}' is not a size in bytes (e.g. 1073741824, 512M, 8G)",
                                         kMemoryBudgetEnv, singleLine(env, 60)));
        return bytes;
    }
    return std::min(physicalMemory(), addressSpaceLimit()) / 2;
}

bool fitsMemoryBudget(std::uint64_t bytes, std::uint64_t alreadyCounted) {
    const std::uint64_t budget = memoryBudgetBytes();
    return alreadyCounted <= budget && bytes <= budget - alreadyCounted;
}

std::string describeBytes(std::uint64_t bytes) {
    if (bytes >= (1ull << 30)) return fmt::format("{:.3f} GiB ({} bytes)", double(bytes) / double(1ull << 30), bytes);
    return fmt::format("{:.3f} MiB ({} bytes)", double(bytes) / double(1ull << 20), bytes);
}

std::string overBudgetMessage(const std::string& what, std::uint64_t bytes) {
    return fmt::format("{} needs {}, over the memory budget of {} (set {} to change it)", what,
                       describeBytes(bytes), describeBytes(memoryBudgetBytes()), kMemoryBudgetEnv);
}

}  // namespace vdbmarch
