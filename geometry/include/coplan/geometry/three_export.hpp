#pragma once
// A collision scene's geometry in three.js's own JSON formats, for the HTML viewer
// (`coplan ... --view`, docs/cli.md): every element's shapes as geometries three.js's
// ObjectLoader.parseGeometries() reads (BufferGeometry for meshes, BoxGeometry, SphereGeometry,
// CylinderGeometry, CapsuleGeometry for primitives), with their poses in the element frame,
// and the element's sphere cover.

#include <string>

#include "coplan/geometry/collision.hpp"

namespace coplan {

/// JSON text {"geometries": [...], "elements": [...]}: elements[id] for every element id of
/// `model` (built from `scene`), {"name", "kind": "body"|"obstacle"|"object", "robot" (index or
/// -1), "body" (index or -1), "shapes": [{"geometry": uuid, "matrix": [16, column-major,
/// element frame]}], "spheres": [[x, y, z, r], ...] (element frame)}. A mesh shared by several
/// shapes is written once. Coordinates are rounded to 1 um; names are JSON strings (escaped
/// by the JSON writer; the text may still hold '<', see htmlSafeJson).
std::string threeSceneJson(const CollisionScene& scene, const CollisionModel& model);

/// `json` with every '<', '>' and '&' written as a \u escape (valid JSON, same value), so the
/// text can sit inside an HTML <script> element: no "</script>" or "<!--" can appear.
std::string htmlSafeJson(const std::string& json);

}  // namespace coplan
