// Inputs that used to hang or exhaust memory: FIFOs, devices and directories given as input files, a PNG
// header claiming 65535 x 65535 pixels, a bzip2 bomb, huge GeoJSON radii and grow distances. Each is now a
// one-line perennial::InputError (OptionsError for an option) naming the file.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "perennial/core/error.hpp"
#include "perennial/evaluation/tum.hpp"
#include "perennial/evaluation/xyt_poses.hpp"
#include "perennial/io/png_image.hpp"
#include "perennial/io/regular_file.hpp"
#include "perennial/map/fixed_mask.hpp"
#include "perennial/map/map_metadata.hpp"
#include "perennial/map/tile_store.hpp"
#include "perennial/mapping/carmen_log.hpp"
#include "perennial/sensor/dataset/csv_io.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_reader.hpp"

namespace perennial {
namespace {

struct Scratch {
  std::filesystem::path dir = std::filesystem::temp_directory_path() /
                              ("perennial_fuzzreg_" + std::to_string(::getpid()) + "_" +
                               ::testing::UnitTest::GetInstance()->current_test_info()->name());
  Scratch() { std::filesystem::create_directories(dir); }
  ~Scratch() { std::filesystem::remove_all(dir); }
};

template <typename F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(InputFilesFuzzRegression, FifoDeviceAndDirectoryAreRefusedByEveryReader) {
  Scratch s;
  const auto fifo = s.dir / "fifo.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const std::filesystem::path& p : {fifo, std::filesystem::path("/dev/zero"), s.dir}) {
    const std::vector<std::string> messages = {
        input_error([&] { sensor::read_imu_csv(p); }),
        input_error([&] { io::read_gray_png(p); }),
        input_error([&] { sensor::read_vlp16_pcap(p); }),
        input_error([&] { mapping::read_carmen_log(p); }),
        input_error([&] { (void)evaluation::read_tum_file(p); }),
        input_error([&] { (void)evaluation::read_xyt_poses_file(p); }),
        input_error([&] { map::read_map_metadata(p); }),
        input_error([&] { map::read_mask_geojson(p, Georeference{}); }),
    };
    for (const std::string& m : messages) {
      EXPECT_TRUE(contains(m, p.string())) << m;
      EXPECT_TRUE(contains(m, "is not a regular file")) << m;
    }
  }
  EXPECT_NO_THROW(io::require_regular_file(s.dir / "missing", "file"));  // the caller's open reports it
}

void chunk(std::vector<unsigned char>& b, const char* type, const std::vector<unsigned char>& data) {
  const auto be32 = [&](uLong v) {
    for (int i = 3; i >= 0; --i) b.push_back(static_cast<unsigned char>(v >> (8 * i)));
  };
  be32(data.size());
  const std::size_t start = b.size();
  b.insert(b.end(), type, type + 4);
  b.insert(b.end(), data.begin(), data.end());
  be32(crc32(0, b.data() + start, static_cast<uInt>(b.size() - start)));
}

// A valid PNG of 1 kB whose header claims 65535 x 65535 pixels: 4.2 GB and 23 s before its error, once.
std::vector<unsigned char> huge_png() {
  std::vector<unsigned char> b = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  chunk(b, "IHDR", {0, 0, 0xff, 0xff, 0, 0, 0xff, 0xff, 8, 0, 0, 0, 0});
  std::vector<unsigned char> zeros(100000, 0), idat(1000);
  uLongf n = idat.size();
  compress(idat.data(), &n, zeros.data(), zeros.size());
  idat.resize(n);
  chunk(b, "IDAT", idat);
  chunk(b, "IEND", {});
  return b;
}

TEST(InputFilesFuzzRegression, PngClaimingHugeDimensionsIsRefusedBeforeAllocation) {
  Scratch s;
  const auto file = s.dir / "huge.png";
  const std::vector<unsigned char> bytes = huge_png();
  std::ofstream(file, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  const std::string m = input_error([&] { io::read_gray_png(file); });
  EXPECT_TRUE(contains(m, file.string() + ": PNG of 65535 x 65535 pixels")) << m;
  EXPECT_TRUE(contains(input_error([&] { io::decode_gray_png(bytes, "mem"); }), "mem: PNG of 65535"));
  // A caller expecting tiles passes their size.
  io::GrayImage tile;
  tile.width = tile.height = 301;
  tile.pixels.assign(301 * 301, 7);
  io::write_gray_png(s.dir / "tile.png", tile);
  EXPECT_TRUE(contains(input_error([&] { io::read_gray_png(s.dir / "tile.png", 300); }), "301 x 301"));
  EXPECT_EQ(io::read_gray_png(s.dir / "tile.png").pixels.size(), 301u * 301u);
}

TEST(InputFilesFuzzRegression, DecompressionBombIsRefused) {
  Scratch s;
  const auto plain = s.dir / "zeros.clf";
  {
    std::ofstream out(plain, std::ios::binary);
    const std::string line(1 << 20, ' ');
    for (int i = 0; i < 64; ++i) out << line;  // 64 MiB of spaces
  }
  ASSERT_EQ(std::system(("bzip2 -k " + plain.string()).c_str()), 0);
  ASSERT_EQ(std::system(("gzip -k " + plain.string()).c_str()), 0);
  for (const char* ext : {".bz2", ".gz"}) {
    const std::filesystem::path file = plain.string() + ext;
    ASSERT_LT(std::filesystem::file_size(file), 64u * 1024u * 1024u / 1000u);
    const std::string m = input_error([&] { mapping::read_carmen_log(file); });
    EXPECT_TRUE(contains(m, file.string() + ": decompresses to more than")) << m;
    EXPECT_TRUE(contains(input_error([&] { mapping::read_text_maybe_compressed(file); }), "decompresses to"));
  }
  // A real log streams as before.
  const auto log = s.dir / "small.clf";
  std::ofstream(log) << "ODOM 1.0 2.0 0.5 0 0 0 100.0 nohost 0.0\n"
                        "FLASER 3 1.0 2.0 3.0 1.0 2.0 0.5 1.0 2.0 0.5 100.5 nohost 0.5\n";
  ASSERT_EQ(std::system(("bzip2 -k " + log.string() + " && gzip -k " + log.string()).c_str()), 0);
  for (const char* ext : {".bz2", ".gz", ""})
    EXPECT_EQ(mapping::read_carmen_log(std::filesystem::path(log.string() + ext)).scans.size(), 1u) << ext;
  std::ofstream(s.dir / "bad.clf.bz2") << "not bzip2";
  EXPECT_TRUE(contains(input_error([&] { mapping::read_carmen_log(s.dir / "bad.clf.bz2"); }), "bzip2"));
}

TEST(InputFilesFuzzRegression, HugeGeoJsonRadiusWidthAndGrowAreRefused) {
  Scratch s;
  const auto point = s.dir / "point.geojson";
  std::ofstream(point) << R"({"type": "Feature", "properties": {"radius_m": 1e7},
                              "geometry": {"type": "Point", "coordinates": [0, 0]}})";
  const std::string m = input_error([&] { map::read_mask_geojson(point, Georeference{}); });
  EXPECT_TRUE(contains(m, point.string() + ": feature 0: radius_m 10000000 is not in [0, 1000] m")) << m;
  const auto band = s.dir / "band.geojson";
  std::ofstream(band) << R"({"type": "Feature", "properties": {"width_m": 5000},
                             "geometry": {"type": "LineString", "coordinates": [[0, 0], [0.001, 0]]}})";
  EXPECT_TRUE(contains(input_error([&] { map::read_mask_geojson(band, Georeference{}); }), "width_m 5000"));
  const auto empty = s.dir / "empty.geojson";
  std::ofstream(empty) << R"({"type": "LineString", "coordinates": []})";
  EXPECT_TRUE(contains(input_error([&] { map::read_mask_geojson(empty, Georeference{}); }), "no position"));
  // A grow distance of 1000 km, and a polygon 20 km wide, would rasterize for hours.
  const map::TileStore store = map::TileStore::create(s.dir / "map", map::MapMetadata{});
  const std::vector<map::MaskShape> disc = {{map::MaskShape::Kind::kDisc, {{{5.0, 5.0}}}, 0.25}};
  map::MaskRasterOptions o;
  o.grow_m = 1e6;
  EXPECT_THROW(map::rasterize_mask(store, disc, o), OptionsError);
  const std::vector<map::MaskShape> wide = {
      {map::MaskShape::Kind::kPolygon, {{{0.0, 0.0}, {20000.0, 0.0}, {20000.0, 20000.0}}}, 0.0}};
  EXPECT_TRUE(
      contains(input_error([&] { map::rasterize_mask(store, wide); }), "mask shape 1: 20000 m x 20000 m"));
  EXPECT_EQ(map::rasterize_mask(store, disc).tiles, 1u);
}

}  // namespace
}  // namespace perennial
