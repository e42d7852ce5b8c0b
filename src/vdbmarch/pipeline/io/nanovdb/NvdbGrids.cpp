#include "vdbmarch/pipeline/io/nanovdb/NvdbGrids.h"

#include <nanovdb/NanoVDB.h>
#include <nanovdb/util/NanoToOpenVDB.h>

namespace vdbmarch {

namespace {

// What OpenVDB's nodes of a 5-4-3 tree take at most, per node, with double values.
constexpr std::uint64_t kLeafBytes = 512 * 8 + 256, kLowerBytes = 4096 * 16 + 1024, kUpperBytes = 32768 * 16 + 8192;

}  // namespace

VdbLayout vdbLayoutOfNvdb(const NvdbLayout& layout) {
    VdbLayout v;
    v.fileBytes = layout.fileBytes;
    v.hasGridOffsets = true;  // a grid is read alone
    for (const NvdbGridInfo& g : layout.grids) {
        VdbGridLayout l;
        l.name = l.uniqueName = l.metaName = g.name;
        l.treeType = g.type == "double" ? "Tree_double_5_4_3" : "Tree_float_5_4_3";
        l.treeChecked = true;
        l.streamStart = g.offset;
        l.streamBytes = g.fileBytes;
        l.leafCount = g.nodes[0];
        l.internalCount = std::uint64_t(g.nodes[1]) + g.nodes[2];
        // The decoded tree, and the checked buffer beside it while it decodes.
        l.memoryBytes = g.nodes[0] * kLeafBytes + g.nodes[1] * kLowerBytes + g.nodes[2] * kUpperBytes + g.gridBytes;
        l.activeVoxels = g.voxels;
        for (int a = 0; a < 3; ++a) {
            l.activeMin[a] = g.indexLo[a];
            l.activeMax[a] = g.indexHi[a];
        }
        l.gridClass = g.gridClass;
        v.gridNames.push_back(g.name);
        v.grids.push_back(std::move(l));
    }
    return v;
}

openvdb::GridBase::Ptr readNvdbAsOpenVdb(const std::string& path, const NvdbLayout& layout, std::size_t index) {
    const NvdbGrid g = readNvdbGrid(path, layout, index);
    const std::uint8_t* bytes = g.bytes.get();
    switch (nanovdb::GridType(g.info.gridType)) {
        case nanovdb::GridType::Float:
            return nanovdb::nanoToOpenVDB(*reinterpret_cast<const nanovdb::NanoGrid<float>*>(bytes));
        case nanovdb::GridType::Double:
            return nanovdb::nanoToOpenVDB(*reinterpret_cast<const nanovdb::NanoGrid<double>*>(bytes));
        case nanovdb::GridType::Fp4:
            return nanovdb::nanoToOpenVDB(*reinterpret_cast<const nanovdb::NanoGrid<nanovdb::Fp4>*>(bytes));
        case nanovdb::GridType::Fp8:
            return nanovdb::nanoToOpenVDB(*reinterpret_cast<const nanovdb::NanoGrid<nanovdb::Fp8>*>(bytes));
        case nanovdb::GridType::Fp16:
            return nanovdb::nanoToOpenVDB(*reinterpret_cast<const nanovdb::NanoGrid<nanovdb::Fp16>*>(bytes));
        case nanovdb::GridType::FpN:
            return nanovdb::nanoToOpenVDB(*reinterpret_cast<const nanovdb::NanoGrid<nanovdb::FpN>*>(bytes));
        default: break;  // readNvdbGrid refuses the rest
    }
    return nullptr;
}

}  // namespace vdbmarch
