#include "vdbmarch/engine/field/BrickPool.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstring>
#include <unordered_map>

#include "vdbmarch/core/Saturating.h"

namespace vdbmarch {

void BrickPool::parallelRanges(std::size_t count, const std::function<void(std::size_t, std::size_t)>& work) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 64),
                      [&](const tbb::blocked_range<std::size_t>& r) { work(r.begin(), r.end()); });
}

bool BrickPool::assign(const std::vector<std::pair<bool, float>>& uniform, std::uint64_t maxBytes) {
    // In slot order, so the pool's layout is the same for any thread count; uniform
    // bricks of one value (compared as bits) share the first one's stored brick.
    std::vector<std::uint32_t> stored(uniform.size());
    std::unordered_map<std::uint32_t, std::uint32_t> byValue;
    std::vector<float> fills;  // the value of each stored uniform brick, by stored index
    std::vector<std::uint32_t> fillIndex;
    std::uint64_t count = 0;
    for (std::size_t s = 0; s < uniform.size(); ++s) {
        if (uniform[s].first) {
            std::uint32_t bits;
            std::memcpy(&bits, &uniform[s].second, sizeof bits);
            const auto [it, fresh] = byValue.emplace(bits, std::uint32_t(count));
            if (fresh) {
                fills.push_back(uniform[s].second);
                fillIndex.push_back(std::uint32_t(count));
                ++count;
            }
            stored[s] = it->second;
        } else {
            stored[s] = std::uint32_t(count++);
        }
        if (count > UINT32_MAX) return false;
    }
    const std::uint64_t bytes = saturatingAdd(saturatingMul(count, std::uint64_t(kValues) * sizeof(float)),
                                              saturatingMul(std::uint64_t(uniform.size()), sizeof(std::uint32_t)));
    if (uniform.empty() || bytes > maxBytes) return false;
    mStored = std::move(stored);
    mValues.resize(std::size_t(count) * kValues);
    for (std::size_t f = 0; f < fills.size(); ++f) {
        float* b = &mValues[std::size_t(fillIndex[f]) * kValues];
        std::fill(b, b + kValues, fills[f]);
    }
    return true;
}

}  // namespace vdbmarch
