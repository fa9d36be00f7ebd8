format: perennial-tiled-map
version: 1
georeference:
  frame: ENU  # x east, y north, z up [m], tangent plane at the origin (WGS84)
  origin:
    latitude_deg: 47.2488
    longitude_deg: -1.55
    altitude_m: 40
  origin_utm:
    zone: 30
    hemisphere: north
    easting_m: 609723.407138
    northing_m: 5233832.57404
tile_size_m: 30
resolution_m: 0.1
cells_per_side: 300
tiles:
  occupancy: tiles/tile_<ix>_<iy>.png
  mask: mask/mask_<ix>_<iy>.png
  coverage: tile (ix, iy) covers [ix, ix+1) * tile_size_m east and [iy, iy+1) * tile_size_m north; image row 0 is its north edge
values:
  occupancy: 0 free .. 100 occupied, 50 never observed
  png: "pixel = 255 - round(2.55 * value): free white, occupied black, unknown grey"
  mask_png: 0 (black) = fixed structure, 255 (white) = not fixed
  ros_map_server: {negate: 0, occupied_thresh: 0.65, free_thresh: 0.196}