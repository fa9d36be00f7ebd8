#pragma once
// The fixed-structure mask of the paper (section V-B: "a binary map, with one value representing areas
// where structures are known to be fixed"), drawn as GeoJSON (WGS84 lon/lat, RFC 7946) -- the simulator's
// fixed_structures.geojson or a layer a user draws in QGIS -- and rasterised onto the map's mask tiles.
//   Polygon / MultiPolygon: cells whose centre is inside (holes respected);
//   Point / MultiPoint: a disc of properties.radius_m (default below), e.g. a trunk, a post, a light;
//   LineString / MultiLineString: a band of properties.width_m (default below), e.g. a wall or a kerb.
#include <filesystem>
#include <vector>

#include "perennial/map/tile_store.hpp"

namespace perennial::map {

struct MaskShape {
  enum class Kind { kPolygon, kDisc, kBand };
  Kind kind = Kind::kPolygon;
  std::vector<std::vector<Vec2>> rings;  ///< polygon: outer ring then holes; band: the polyline; disc: centre
  double size_m = 0.0;                   ///< disc radius or band width [m]
};

struct MaskRasterOptions {
  double default_radius_m = 0.25;  ///< Points without radius_m
  double default_width_m = 0.30;   ///< LineStrings without width_m
  double grow_m = 0.0;             ///< dilate every shape by this much (map and GPS errors) [m]
  bool replace = false;            ///< clear the existing mask of touched tiles first (else OR into it)
};

struct MaskRasterStats {
  std::size_t shapes = 0;
  std::size_t tiles = 0;
  std::size_t fixed_cells = 0;  ///< cells marked fixed by the shapes
};

/// Reads the shapes of a GeoJSON FeatureCollection, Feature or geometry into the map frame.
/// Throws InputError naming the file (and the feature index) on anything it cannot read.
std::vector<MaskShape> read_mask_geojson(const std::filesystem::path& file, const Georeference& georeference);

/// Marks the cells of the shapes as fixed in the mask tiles (writes only mask files, atomically).
MaskRasterStats rasterize_mask(const TileStore& store, const std::vector<MaskShape>& shapes,
                               const MaskRasterOptions& options = {});

}  // namespace perennial::map
