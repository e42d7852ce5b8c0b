// Writes the layout fuzzer's seed corpus (tests/fuzz/corpus/layout/): small VDB files made
// with OpenVDB covering the layouts the pre-read walks (float, half, double, int, vec3,
// bool, mask; blosc, zip, none, active-mask compression; tiles at every level; several
// and repeated grid names; an instance; a stream-written file). Not part of the build:
//   g++ -std=c++17 -O1 tests/fuzz/make_layout_seeds.cpp -o /tmp/seeds -I/usr/include/Imath -lopenvdb -ltbb -lImath-3_1 && /tmp/seeds DIR
#include <fstream>
#include <string>

#include "vdbmarch/core/openvdb/Grids.h"
#include <openvdb/io/Stream.h>

using namespace openvdb;

template <class GridT>
typename GridT::Ptr small(const std::string& name, typename GridT::ValueType v) {
    auto g = GridT::create();
    g->setName(name);
    auto acc = g->getAccessor();
    for (int i = 0; i < 3; ++i) acc.setValue(Coord(i, i / 2, i), v);
    return g;
}

void write(const std::string& path, const GridPtrVec& grids, uint32_t compression) {
    io::File f(path);
    f.setCompression(compression);
    f.write(grids);
}

int main(int argc, char** argv) {
    initialize();
    const std::string dir = argc > 1 ? argv[1] : ".";
    auto f = small<FloatGrid>("density", 0.5f);
    f->setGridClass(GRID_FOG_VOLUME);
    write(dir + "/float_blosc.vdb", {f}, io::COMPRESS_BLOSC | io::COMPRESS_ACTIVE_MASK);
    write(dir + "/float_zip.vdb", {f}, io::COMPRESS_ZIP | io::COMPRESS_ACTIVE_MASK);
    auto h = f->deepCopy();
    h->setSaveFloatAsHalf(true);
    h->setTransform(math::Transform::createLinearTransform(0.25));
    write(dir + "/half_mask.vdb", {h}, io::COMPRESS_ACTIVE_MASK);
    auto t = FloatGrid::create(0.0f);
    t->setName("tiles");
    t->tree().addTile(1, Coord(0, 0, 0), 1.0f, true);
    t->tree().addTile(2, Coord(128, 0, 0), 2.0f, true);
    t->tree().setValue(Coord(-5, 3, 2), 4.0f);
    write(dir + "/tiles.vdb", {t}, io::COMPRESS_BLOSC | io::COMPRESS_ACTIVE_MASK);
    auto d = small<DoubleGrid>("density", 0.25);
    auto i = small<Int32Grid>("flags", 7);
    auto v = small<Vec3SGrid>("vel", Vec3s(1, 2, 3));
    v->setTransform(math::Transform::createLinearTransform(Mat4d(2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 3, 0, 1, 2, 3, 1)));
    write(dir + "/multi.vdb", {d, i, v}, io::COMPRESS_BLOSC | io::COMPRESS_ACTIVE_MASK);
    auto b = small<BoolGrid>("mask", true);
    auto m = MaskGrid::create();
    m->setName("m");
    m->tree().setValueOn(Coord(1, 2, 3));
    write(dir + "/bool.vdb", {b}, io::COMPRESS_BLOSC);
    write(dir + "/mask.vdb", {m}, io::COMPRESS_ACTIVE_MASK);
    auto inst = f->copyGrid();  // shares f's tree: written as an instance
    inst->setName("density");
    write(dir + "/same_name_instance.vdb", {f, inst}, io::COMPRESS_BLOSC | io::COMPRESS_ACTIVE_MASK);
    auto e = FloatGrid::create();
    e->setName("empty");
    e->insertMeta("file_bbox_max", Vec3IMetadata(Vec3i(200000)));
    write(dir + "/empty.vdb", {e}, io::COMPRESS_BLOSC | io::COMPRESS_ACTIVE_MASK);
    {
        std::ofstream os(dir + "/stream.vdb", std::ios::binary);
        io::Stream(os).write(GridCPtrVec{f});
    }
    return 0;
}
