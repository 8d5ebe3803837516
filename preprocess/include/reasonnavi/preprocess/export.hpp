// reasonnavi/preprocess/export.hpp
//
// Exports of a preprocessed floor for other tools (issue 2, `reasonnavi export`):
//   - a 16-bit grey PNG the size of the map grid, pixel = room number 1..K, 0 = no room;
//   - GeoJSON (RFC 7946 FeatureCollection) in the map's planar metres (x east, y north), not
//     WGS84. The collection declares this with a `crs` member of type "name" whose name is a
//     WKT2 engineering CRS (LocalCrsWkt); GDAL, and so QGIS, read it as a local Cartesian CRS
//     in metres instead of longitude/latitude. A foreign member "grid" holds frame "map",
//     resolution_m, origin [x, y] (lower-left corner of the grid), rows and cols. Features:
//     one Polygon per room (outer ring counter-clockwise, holes clockwise, rings closed) with
//     properties kind "room", number, name, type, area_m2; one Point per node with kind
//     "node", number (within its room), id and room (the room number, null if none); per
//     adjacent pair, one LineString per door (kind "door", rooms [a, b], width_m) and one
//     LineString between the two label points (kind "adjacency", rooms [a, b],
//     shared_boundary_m, doors = the door count);
//   - CSV of nodes: id,number,room,x_m,y_m (room empty if none);
//   - every render as PNG with readable names: overview.png, room_03.png, room_03_nodes.png
//     (room numbers zero-padded to the width of the largest number, at least 2 digits).
// Each writer creates missing parent directories and writes through a temporary file renamed
// into place, so a failure leaves no partial file.
//
// Example:
//   RN_RETURN_IF_ERROR(WriteGeoJson(site, "site.geojson"));
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/site.hpp"

namespace reasonnavi::preprocess {

// Errors: kInvalidArgument (room_labels size differs from the grid, a label > 65535);
//         kPermissionDenied (cannot write `path`).
Status WriteRoomsPng(const SiteMap& site, const std::filesystem::path& path);

// The WKT2 engineering CRS of a site's map frame: Cartesian, x east, y north, metres; its
// datum is named after the site ("<site_name> map origin").
std::string LocalCrsWkt(std::string_view site_name);
// The GeoJSON member `"crs":{"type":"name","properties":{"name":<LocalCrsWkt>}}` (no comma).
std::string GeoJsonCrsMember(std::string_view site_name);

// The GeoJSON text itself (deterministic; used by WriteGeoJson and tests).
std::string GeoJsonText(const SiteMap& site);
// Errors: kPermissionDenied (cannot write `path`).
Status WriteGeoJson(const SiteMap& site, const std::filesystem::path& path);

// Errors: kPermissionDenied (cannot write `path`).
Status WriteNodesCsv(const SiteMap& site, const std::filesystem::path& path);

// File name of a render inside WriteRenders' directory, e.g. "room_03_nodes.png".
std::string RenderFileName(const SiteMap& site, const Render& render);
// Errors: kPermissionDenied (cannot create `dir` or write a file in it).
Status WriteRenders(const SiteMap& site, const std::filesystem::path& dir);

}  // namespace reasonnavi::preprocess
