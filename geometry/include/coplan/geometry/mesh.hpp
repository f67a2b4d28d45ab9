#pragma once
// Triangle-mesh loading (assimp: STL, OBJ, PLY, DAE, OFF, 3DS, glTF), unit scaling and checks.

#include <memory>
#include <string>
#include <vector>

#include "coplan/geometry/shapes.hpp"

namespace coplan {

struct MeshLoadOptions {
  Vec3 scale = Vec3::Ones();  ///< per-axis factor applied after `units`
  double units = 1.0;         ///< metres per file unit: 1 (m), 0.01 (cm), 0.001 (mm)
  bool allow_non_manifold = false;  ///< accept edges shared by more than two triangles
  bool require_closed = false;      ///< reject meshes with boundary (open) edges
};

/// Metres per unit for "m", "cm", "mm", "in"; throws ModelError naming `source` otherwise.
double unitsFromName(const std::string& name, const std::string& source);

/// Topology report of a mesh (after welding identical vertices).
struct MeshInfo {
  int vertices = 0;
  int triangles = 0;
  int degenerate_triangles = 0;  ///< zero area (dropped by loadMesh)
  int boundary_edges = 0;        ///< edges of one triangle: the mesh is open
  int non_manifold_edges = 0;    ///< edges of three or more triangles
  bool closed() const { return boundary_edges == 0 && non_manifold_edges == 0; }
};

MeshInfo analyzeMesh(const TriangleMesh& mesh);

/// Loads every mesh of the file (node transforms applied, COLLADA unit honoured, COLLADA
/// up-axis left as written: z stays up), welds identical vertices and drops zero-area
/// triangles. Throws ModelError "path: ..." for a missing file, an unsupported format, a parse
/// error, no triangles, a non-finite vertex, only degenerate triangles, non-manifold edges
/// (unless allowed) and open edges (when require_closed).
std::shared_ptr<const TriangleMesh> loadMesh(const std::string& path, const MeshLoadOptions& options = {},
                                             MeshInfo* info = nullptr);

/// Checks an in-memory mesh by the same rules (indices in range included); `source` names it.
void validateMesh(const TriangleMesh& mesh, const std::string& source, const MeshLoadOptions& options = {});

/// Splits a mesh's triangles into parts that are each convex up to `tolerance` (m): every
/// vertex of a part lies within `tolerance` of one side of each of the part's triangle planes,
/// so a part's convex hull is a tight outer bound of its triangles. Greedy region growing over
/// shared edges, at most `max_triangles` per part; the parts' triangles are exactly the mesh's
/// (each once), with their vertices renumbered. A collision query against the union of the
/// parts equals one against the mesh; the parts let hull-based lower bounds stay tight on
/// concave meshes (docs/collision.md). Deterministic.
std::vector<TriangleMesh> nearConvexParts(const TriangleMesh& mesh, double tolerance, int max_triangles = 512);

/// The largest one-sided excess of a mesh's vertices over its triangle planes (m): 0 for a
/// convex closed mesh; the measure nearConvexParts bounds per part.
double meshConcavity(const TriangleMesh& mesh);

/// Closed meshes of primitives, for tests and generated geometry. The cylinder is the prism
/// inscribed in the exact cylinder: its facet error is r (1 - cos(pi / segments)).
TriangleMesh makeCylinderMesh(double radius, double length, int segments);
TriangleMesh makeBoxMesh(const Vec3& size);

}  // namespace coplan
