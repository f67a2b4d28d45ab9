#include "coplan/geometry/mesh.hpp"
#include "yaml_reader.hpp"

#include <assimp/postprocess.h>
#include <assimp/ai_assert.h>
#include <assimp/scene.h>

#include <algorithm>
#include <array>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <tuple>
#include <mutex>
#include <filesystem>
#include <deque>
#include <cstdlib>
#include <iterator>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace coplan {

double unitsFromName(const std::string& name, const std::string& source) {
  if (name == "m") return 1.0;
  if (name == "cm") return 0.01;
  if (name == "mm") return 0.001;
  if (name == "in") return 0.0254;
  throw ModelError(source + ": units: expected m, cm, mm or in, got '" + name + "'");
}

namespace {

std::uint64_t edgeKey(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

double triangleArea2(const TriangleMesh& m, const Eigen::Vector3i& t) {
  const Vec3& a = m.vertices[t[0]];
  return (m.vertices[t[1]] - a).cross(m.vertices[t[2]] - a).norm();
}

// Zero area relative to the triangle's size (also catches repeated indices).
bool degenerate(const TriangleMesh& m, const Eigen::Vector3i& t) {
  if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return true;
  const Vec3& a = m.vertices[t[0]];
  const double l2 = std::max({(m.vertices[t[1]] - a).squaredNorm(), (m.vertices[t[2]] - a).squaredNorm(),
                              (m.vertices[t[2]] - m.vertices[t[1]]).squaredNorm()});
  return !(triangleArea2(m, t) > 1e-12 * l2);
}

std::string lowerExtension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace

MeshInfo analyzeMesh(const TriangleMesh& mesh) {
  MeshInfo info;
  info.vertices = static_cast<int>(mesh.vertices.size());
  info.triangles = static_cast<int>(mesh.triangles.size());
  std::unordered_map<std::uint64_t, int> edge_count;
  edge_count.reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles) {
    if (degenerate(mesh, t)) {
      ++info.degenerate_triangles;
      continue;
    }
    for (int e = 0; e < 3; ++e) ++edge_count[edgeKey(t[e], t[(e + 1) % 3])];
  }
  for (const auto& kv : edge_count) {
    if (kv.second == 1) ++info.boundary_edges;
    if (kv.second > 2) ++info.non_manifold_edges;
  }
  return info;
}

void validateMesh(const TriangleMesh& mesh, const std::string& source, const MeshLoadOptions& options) {
  if (mesh.triangles.empty()) throw ModelError(source + ": empty mesh (no triangles)");
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    if (!mesh.vertices[i].allFinite())
      throw ModelError(source + ": vertex " + std::to_string(i) + " is not finite");
  const int nv = static_cast<int>(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
    if (mesh.triangles[i].minCoeff() < 0 || mesh.triangles[i].maxCoeff() >= nv)
      throw ModelError(source + ": triangle " + std::to_string(i) + " has a vertex index outside [0, " +
                       std::to_string(nv) + ")");
  const MeshInfo info = analyzeMesh(mesh);
  if (info.degenerate_triangles == info.triangles)
    throw ModelError(source + ": all " + std::to_string(info.triangles) + " triangles are degenerate (zero area)");
  if (!options.allow_non_manifold && info.non_manifold_edges > 0)
    throw ModelError(source + ": non-manifold mesh: " + std::to_string(info.non_manifold_edges) +
                     " edges are shared by more than two triangles");
  if (options.require_closed && info.boundary_edges > 0)
    throw ModelError(source + ": open mesh: " + std::to_string(info.boundary_edges) + " boundary edges");
}

namespace {

// Pre-checks of the text formats on which the system's assimp (5.2) aborts or never returns
// (found by fuzzing): ASCII PLY whose body disagrees with its header, PLY without end_header,
// COLLADA and OBJ with non-numeric or non-finite numbers.
void precheckPly(const std::string& path, const std::string& text) {
  const std::size_t end = text.find("end_header");
  if (text.rfind("ply", 0) != 0) throw ModelError(path + ": not a PLY file (no 'ply' magic)");
  if (end == std::string::npos) throw ModelError(path + ": PLY header has no end_header");
  std::istringstream header(text.substr(0, end));
  std::string line;
  bool ascii = false;
  long long declared = 0;
  while (std::getline(header, line)) {
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "format") {
      std::string kind;
      ls >> kind;
      ascii = kind == "ascii";
    } else if (word == "element") {
      std::string name, count;
      ls >> name >> count;
      char* stop = nullptr;
      const long long c = std::strtoll(count.c_str(), &stop, 10);
      if (count.empty() || *stop != '\0' || c < 0 || c > 100000000)
        throw ModelError(path + ": PLY element '" + name + "': bad count '" + count + "'");
      declared += c;
    }
  }
  if (!ascii) return;
  std::istringstream body(text.substr(text.find('\n', end) == std::string::npos ? text.size() : text.find('\n', end) + 1));
  long long lines = 0;
  while (std::getline(body, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) ++lines;
  if (lines != declared)
    throw ModelError(path + ": PLY header declares " + std::to_string(declared) + " element lines, the body has " +
                     std::to_string(lines));
}

bool finiteNumber(const std::string& token) {
  char* stop = nullptr;
  const double v = std::strtod(token.c_str(), &stop);
  return !token.empty() && *stop == '\0' && std::isfinite(v);
}

void precheckCollada(const std::string& path, const std::string& text) {
  // Numeric element contents.
  for (const char* tag : {"float_array", "int_array", "p", "vcount", "v"}) {
    const std::string open = std::string("<") + tag;
    for (std::size_t pos = text.find(open); pos != std::string::npos; pos = text.find(open, pos + 1)) {
      const char next = pos + open.size() < text.size() ? text[pos + open.size()] : '\0';
      if (next != '>' && next != ' ' && next != '\t' && next != '\n' && next != '\r') continue;
      const std::size_t gt = text.find('>', pos);
      const std::size_t close = text.find(std::string("</") + tag + ">", pos);
      if (gt == std::string::npos || close == std::string::npos || close < gt)
        throw ModelError(path + ": COLLADA <" + tag + "> is not closed");
      std::istringstream values(text.substr(gt + 1, close - gt - 1));
      std::string token;
      while (values >> token)
        if (!finiteNumber(token))
          throw ModelError(path + ": COLLADA <" + tag + ">: not a finite number: '" + token.substr(0, 40) + "'");
    }
  }
  // Integer attributes that size arrays.
  for (const char* attr : {" count=\"", " stride=\"", " offset=\"", " set=\""}) {
    const std::string a = attr;
    for (std::size_t pos = text.find(a); pos != std::string::npos; pos = text.find(a, pos + 1)) {
      const std::size_t start = pos + a.size(), stop = text.find('"', start);
      const std::string value = stop == std::string::npos ? std::string() : text.substr(start, stop - start);
      char* end = nullptr;
      const long long v = std::strtoll(value.c_str(), &end, 10);
      if (value.empty() || *end != '\0' || v < 0 || v > 1000000000)
        throw ModelError(path + ": COLLADA attribute" + a.substr(0, a.size() - 2) + ": expected a count, got '" +
                         value.substr(0, 40) + "'");
    }
  }
}

void precheckObj(const std::string& path, const std::string& text) {
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.rfind("v ", 0) != 0 && line.rfind("v\t", 0) != 0) continue;
    std::istringstream ls(line.substr(2));
    std::string token;
    int coordinates = 0;
    while (ls >> token && coordinates < 3) {
      if (!finiteNumber(token))
        throw ModelError(path + ": line " + std::to_string(number) + ": vertex coordinate is not finite: '" +
                         token.substr(0, 40) + "'");
      ++coordinates;
    }
    if (coordinates < 3) throw ModelError(path + ": line " + std::to_string(number) + ": vertex needs 3 coordinates");
  }
}

}  // namespace

namespace {

std::shared_ptr<const TriangleMesh> loadMeshFromFile(const std::string& path, const MeshLoadOptions& options,
                                                     MeshInfo* info_out);

// Meshes already loaded in this process, by path, file size, modification time and content
// hash (so an edited file is read again) and options. Robot files name the same meshes again and again (a
// benchmark loads the robot once per problem), and assimp 5.2's OBJ importer spends ~50 ms on
// even a 200-triangle file (it clears a 16 MB line buffer per file).
struct MeshCacheKey {
  std::string path;
  std::uintmax_t size;
  std::filesystem::file_time_type mtime;
  std::size_t content_hash;
  std::array<double, 4> scale_units;
  bool allow_non_manifold, require_closed;
  bool operator<(const MeshCacheKey& o) const {
    return std::tie(path, size, mtime, content_hash, scale_units, allow_non_manifold, require_closed) <
           std::tie(o.path, o.size, o.mtime, o.content_hash, o.scale_units, o.allow_non_manifold, o.require_closed);
  }
};
struct MeshCacheEntry {
  std::shared_ptr<const TriangleMesh> mesh;
  MeshInfo info;
};
constexpr std::size_t kMeshCacheEntries = 256;  // oldest dropped beyond (files, not bytes)

}  // namespace

std::shared_ptr<const TriangleMesh> loadMesh(const std::string& path, const MeshLoadOptions& options,
                                             MeshInfo* info_out) {
  std::error_code ec_size, ec_time;
  const std::uintmax_t size = std::filesystem::file_size(path, ec_size);
  const auto mtime = std::filesystem::last_write_time(path, ec_time);
  if (ec_size || ec_time || std::filesystem::is_directory(path)) return loadMeshFromFile(path, options, info_out);
  // The content's hash too: a file rewritten within one modification-time tick, or replaced
  // with its time kept (cp -p, tar), at the same size must not return the old mesh. Reading
  // the bytes costs little next to parsing them.
  std::ifstream in(path, std::ios::binary);
  if (!in) return loadMeshFromFile(path, options, info_out);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const MeshCacheKey key{path, size, mtime, std::hash<std::string>{}(bytes),
                         {options.scale.x(), options.scale.y(), options.scale.z(), options.units},
                         options.allow_non_manifold, options.require_closed};
  static std::mutex mutex;
  static std::map<MeshCacheKey, MeshCacheEntry> cache;
  static std::deque<MeshCacheKey> order;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = cache.find(key); it != cache.end()) {
      if (info_out) *info_out = it->second.info;
      return it->second.mesh;
    }
  }
  MeshInfo info;
  auto mesh = loadMeshFromFile(path, options, &info);  // throws for bad files: never cached
  const std::lock_guard<std::mutex> lock(mutex);
  if (cache.emplace(key, MeshCacheEntry{mesh, info}).second) {
    order.push_back(key);
    if (order.size() > kMeshCacheEntries) {
      cache.erase(order.front());
      order.pop_front();
    }
  }
  if (info_out) *info_out = info;
  return mesh;
}

namespace {

std::shared_ptr<const TriangleMesh> loadMeshFromFile(const std::string& path, const MeshLoadOptions& options,
                                                     MeshInfo* info_out) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ModelError(path + ": is a directory; expected a mesh file");
  if (!std::ifstream(path).good()) throw ModelError(path + ": mesh file not found or not readable");
  const std::string ext = lowerExtension(path);
  static const char* const kSupported[] = {"stl", "obj", "ply", "dae", "off", "3ds", "gltf", "glb"};
  if (std::none_of(std::begin(kSupported), std::end(kSupported), [&](const char* e) { return ext == e; }))
    throw ModelError(path + ": unsupported mesh format '" + ext + "' (expected stl, obj, ply, dae, off, 3ds, gltf, glb)");
  if (!options.scale.allFinite() || (options.scale.array() <= 0.0).any() || !(options.units > 0.0))
    throw ModelError(path + ": scale and units must be positive");

  if (ext == "ply" || ext == "dae" || ext == "obj") {
    const std::string text = detail::readTextFile(path, "mesh file");
    if (ext == "ply") precheckPly(path, text);
    if (ext == "dae") precheckCollada(path, text);
    if (ext == "obj") precheckObj(path, text);
  }

  Assimp::Importer importer;
  // Keep COLLADA's z-up as written (assimp would rotate it to y-up); its <unit> is applied.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = nullptr;
  try {
    scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType |
                                        aiProcess_PreTransformVertices);
  } catch (const std::exception& e) {
    throw ModelError(path + ": cannot read mesh: " + e.what());
  }
  if (!scene || !scene->mRootNode)
    throw ModelError(path + ": cannot read mesh: " + std::string(importer.GetErrorString()));

  auto mesh = std::make_shared<TriangleMesh>();
  mesh->source = path;
  // Weld identical positions across sub-meshes (exact match) so topology checks see shared edges.
  std::map<std::array<double, 3>, int> index_of;
  const Vec3 k = options.units * options.scale;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    std::vector<int> remap(am->mNumVertices);
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D& p = am->mVertices[v];
      const Vec3 x(k.x() * p.x, k.y() * p.y, k.z() * p.z);
      if (!x.allFinite()) throw ModelError(path + ": vertex " + std::to_string(v) + " is not finite");
      const auto it = index_of.emplace(std::array<double, 3>{x.x(), x.y(), x.z()}, static_cast<int>(mesh->vertices.size()));
      if (it.second) mesh->vertices.push_back(x);
      remap[v] = it.first->second;
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      mesh->triangles.emplace_back(remap[face.mIndices[0]], remap[face.mIndices[1]], remap[face.mIndices[2]]);
    }
  }
  validateMesh(*mesh, path, options);
  MeshInfo info = analyzeMesh(*mesh);
  // Drop zero-area triangles: they carry no surface and upset BVH fitting.
  mesh->triangles.erase(std::remove_if(mesh->triangles.begin(), mesh->triangles.end(),
                                       [&](const Eigen::Vector3i& t) { return degenerate(*mesh, t); }),
                        mesh->triangles.end());
  if (info_out) *info_out = info;
  return mesh;
}

}  // namespace

namespace {

// Growing part of nearConvexParts: its vertices and, per triangle plane, the lowest and highest
// signed distance of the vertices (the plane's two-sided excess is min(hi, -lo)).
struct PartBuilder {
  const TriangleMesh& mesh;
  double tol;
  std::vector<int> verts, tris;
  std::vector<Vec3> normals;
  std::vector<double> offsets, lo, hi;
  std::vector<int>* stamp = nullptr;  // per mesh vertex: part id + 1 when in this part (shared)
  int id = 0;

  bool planeOf(int t, Vec3& n, double& c) const {
    const auto& T = mesh.triangles[static_cast<std::size_t>(t)];
    const Vec3& a = mesh.vertices[static_cast<std::size_t>(T[0])];
    n = (mesh.vertices[static_cast<std::size_t>(T[1])] - a).cross(mesh.vertices[static_cast<std::size_t>(T[2])] - a);
    const double len = n.norm();
    if (!(len > 1e-15)) return false;
    n /= len;
    c = n.dot(a);
    return true;
  }
  // Whether triangle t can join without any plane's excess exceeding tol.
  bool fits(int t) const {
    const auto& T = mesh.triangles[static_cast<std::size_t>(t)];
    for (std::size_t k = 0; k < normals.size(); ++k) {
      double l = lo[k], h = hi[k];
      for (int j = 0; j < 3; ++j) {
        const double d = normals[k].dot(mesh.vertices[static_cast<std::size_t>(T[j])]) - offsets[k];
        l = std::min(l, d);
        h = std::max(h, d);
      }
      if (std::min(h, -l) > tol) return false;
    }
    Vec3 n;
    double c;
    if (!planeOf(t, n, c)) return true;  // degenerate: no plane of its own
    double l = 0.0, h = 0.0;
    for (const int v : verts) {
      const double d = n.dot(mesh.vertices[static_cast<std::size_t>(v)]) - c;
      l = std::min(l, d);
      h = std::max(h, d);
    }
    return std::min(h, -l) <= tol;
  }
  void add(int t) {
    const auto& T = mesh.triangles[static_cast<std::size_t>(t)];
    for (int j = 0; j < 3; ++j) {
      const int v = T[j];
      if ((*stamp)[static_cast<std::size_t>(v)] == id + 1) continue;
      (*stamp)[static_cast<std::size_t>(v)] = id + 1;
      verts.push_back(v);
      for (std::size_t k = 0; k < normals.size(); ++k) {
        const double d = normals[k].dot(mesh.vertices[static_cast<std::size_t>(v)]) - offsets[k];
        lo[k] = std::min(lo[k], d);
        hi[k] = std::max(hi[k], d);
      }
    }
    Vec3 n;
    double c;
    if (planeOf(t, n, c)) {
      double l = 0.0, h = 0.0;
      for (const int v : verts) {
        const double d = n.dot(mesh.vertices[static_cast<std::size_t>(v)]) - c;
        l = std::min(l, d);
        h = std::max(h, d);
      }
      normals.push_back(n);
      offsets.push_back(c);
      lo.push_back(l);
      hi.push_back(h);
    }
    tris.push_back(t);
  }
};

}  // namespace

std::vector<TriangleMesh> nearConvexParts(const TriangleMesh& mesh, double tolerance, int max_triangles) {
  const int nt = static_cast<int>(mesh.triangles.size());
  // Triangles sharing an edge (vertex indices: loadMesh welds identical vertices).
  std::unordered_map<std::uint64_t, std::vector<int>> by_edge;
  by_edge.reserve(static_cast<std::size_t>(3 * nt));
  for (int t = 0; t < nt; ++t) {
    const auto& T = mesh.triangles[static_cast<std::size_t>(t)];
    for (int j = 0; j < 3; ++j) by_edge[edgeKey(T[j], T[(j + 1) % 3])].push_back(t);
  }
  std::vector<int> part_of(static_cast<std::size_t>(nt), -1);
  std::vector<int> stamp(mesh.vertices.size(), 0);
  PartBuilder b{mesh, tolerance, {}, {}, {}, {}, {}, {}, &stamp, 0};
  std::vector<PartBuilder> grown;
  std::vector<int> queue, tried(static_cast<std::size_t>(nt), -1);
  for (int seed = 0; seed < nt; ++seed) {
    if (part_of[static_cast<std::size_t>(seed)] >= 0) continue;
    b.id = static_cast<int>(grown.size());
    b.verts.clear();
    b.tris.clear();
    b.normals.clear();
    b.offsets.clear();
    b.lo.clear();
    b.hi.clear();
    b.add(seed);
    part_of[static_cast<std::size_t>(seed)] = b.id;
    queue.assign(1, seed);
    // Breadth first over shared edges; a neighbour that does not fit is retried by later parts.
    for (std::size_t qi = 0; qi < queue.size() && static_cast<int>(b.tris.size()) < max_triangles; ++qi) {
      const auto& T = mesh.triangles[static_cast<std::size_t>(queue[qi])];
      for (int j = 0; j < 3 && static_cast<int>(b.tris.size()) < max_triangles; ++j)
        for (const int u : by_edge[edgeKey(T[j], T[(j + 1) % 3])]) {
          if (part_of[static_cast<std::size_t>(u)] >= 0 || tried[static_cast<std::size_t>(u)] == b.id) continue;
          tried[static_cast<std::size_t>(u)] = b.id;
          if (!b.fits(u)) continue;
          b.add(u);
          part_of[static_cast<std::size_t>(u)] = b.id;
          queue.push_back(u);
          if (static_cast<int>(b.tris.size()) >= max_triangles) break;
        }
    }
    grown.push_back(b);
  }
  // Merge pass, small parts first: part p joins a nearby part q when the union is still within
  // the tolerance (p's vertices against q's planes and q's vertices against p's), so the
  // scattered small patches of triangle soups do not each become a shape.
  auto centroid = [&](const PartBuilder& P) {
    Vec3 c = Vec3::Zero();
    for (const int v : P.verts) c += mesh.vertices[static_cast<std::size_t>(v)];
    return Vec3(c / static_cast<double>(P.verts.size()));
  };
  std::vector<int> order(grown.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(),
                   [&](int x, int y) { return grown[static_cast<std::size_t>(x)].tris.size() < grown[static_cast<std::size_t>(y)].tris.size(); });
  std::vector<char> alive(grown.size(), 1);
  std::vector<Vec3> centre(grown.size());
  for (std::size_t i = 0; i < grown.size(); ++i) centre[i] = centroid(grown[i]);
  // P's plane ranges widened by Q's vertices, into lo/hi; false when a plane's excess exceeds
  // the tolerance (then the union is not near-convex).
  auto widened = [&](const PartBuilder& P, const PartBuilder& Q, std::vector<double>& lo, std::vector<double>& hi) {
    lo = P.lo;
    hi = P.hi;
    for (std::size_t k = 0; k < P.normals.size(); ++k) {
      for (const int v : Q.verts) {
        const double d = P.normals[k].dot(mesh.vertices[static_cast<std::size_t>(v)]) - P.offsets[k];
        lo[k] = std::min(lo[k], d);
        hi[k] = std::max(hi[k], d);
      }
      if (std::min(hi[k], -lo[k]) > tolerance) return false;
    }
    return true;
  };
  std::vector<double> q_lo, q_hi, p_lo, p_hi;
  constexpr std::size_t kCandidates = 8;
  // The merge compares every part with every other (to find its nearest): skipped beyond a
  // budget (large scans or unwelded triangle soups), where the grown parts are kept as they are.
  constexpr std::size_t kMergeBudget = 4000;
  if (grown.size() > kMergeBudget) order.clear();
  std::vector<std::pair<double, int>> near;
  for (const int pi : order) {
    PartBuilder& P = grown[static_cast<std::size_t>(pi)];
    near.clear();
    for (std::size_t q = 0; q < grown.size(); ++q)
      if (alive[q] && static_cast<int>(q) != pi &&
          static_cast<int>(grown[q].tris.size() + P.tris.size()) <= max_triangles)
        near.emplace_back((centre[q] - centre[static_cast<std::size_t>(pi)]).squaredNorm(), static_cast<int>(q));
    const std::size_t k = std::min(kCandidates, near.size());
    std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(k), near.end());
    for (std::size_t c = 0; c < k; ++c) {
      PartBuilder& Q = grown[static_cast<std::size_t>(near[c].second)];
      if (!widened(Q, P, q_lo, q_hi) || !widened(P, Q, p_lo, p_hi)) continue;
      // Q takes P: its planes with the widened ranges, P's planes with theirs, the vertices joined.
      Q.lo = q_lo;
      Q.hi = q_hi;
      Q.normals.insert(Q.normals.end(), P.normals.begin(), P.normals.end());
      Q.offsets.insert(Q.offsets.end(), P.offsets.begin(), P.offsets.end());
      Q.lo.insert(Q.lo.end(), p_lo.begin(), p_lo.end());
      Q.hi.insert(Q.hi.end(), p_hi.begin(), p_hi.end());
      for (const int v : P.verts)
        if (std::find(Q.verts.begin(), Q.verts.end(), v) == Q.verts.end()) Q.verts.push_back(v);
      Q.tris.insert(Q.tris.end(), P.tris.begin(), P.tris.end());
      centre[static_cast<std::size_t>(near[c].second)] = centroid(Q);
      alive[static_cast<std::size_t>(pi)] = 0;
      break;
    }
  }
  std::vector<TriangleMesh> parts;
  for (std::size_t i = 0; i < grown.size(); ++i) {
    if (!alive[i]) continue;
    std::vector<int> tris = grown[i].tris;
    std::sort(tris.begin(), tris.end());
    TriangleMesh p;
    p.source = mesh.source;
    std::unordered_map<int, int> renumber;
    for (const int t : tris) {
      Eigen::Vector3i T = mesh.triangles[static_cast<std::size_t>(t)];
      for (int j = 0; j < 3; ++j) {
        const auto [it, fresh] = renumber.emplace(T[j], static_cast<int>(p.vertices.size()));
        if (fresh) p.vertices.push_back(mesh.vertices[static_cast<std::size_t>(T[j])]);
        T[j] = it->second;
      }
      p.triangles.push_back(T);
    }
    parts.push_back(std::move(p));
  }
  return parts;
}

double meshConcavity(const TriangleMesh& mesh) {
  double worst = 0.0;
  for (const auto& T : mesh.triangles) {
    const Vec3& a = mesh.vertices[static_cast<std::size_t>(T[0])];
    Vec3 n = (mesh.vertices[static_cast<std::size_t>(T[1])] - a).cross(mesh.vertices[static_cast<std::size_t>(T[2])] - a);
    const double len = n.norm();
    if (!(len > 1e-15)) continue;
    n /= len;
    double l = 0.0, h = 0.0;
    for (const Vec3& v : mesh.vertices) {
      const double d = n.dot(v - a);
      l = std::min(l, d);
      h = std::max(h, d);
    }
    worst = std::max(worst, std::min(h, -l));
  }
  return worst;
}

TriangleMesh makeCylinderMesh(double radius, double length, int segments) {
  TriangleMesh m;
  m.source = "<generated cylinder>";
  const double h = 0.5 * length;
  for (int i = 0; i < segments; ++i) {
    const double a = 2.0 * M_PI * i / segments;
    m.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), -h);
    m.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), h);
  }
  const int bottom = static_cast<int>(m.vertices.size());
  m.vertices.emplace_back(0, 0, -h);
  m.vertices.emplace_back(0, 0, h);
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    const int b0 = 2 * i, t0 = 2 * i + 1, b1 = 2 * j, t1 = 2 * j + 1;
    m.triangles.emplace_back(b0, b1, t1);
    m.triangles.emplace_back(b0, t1, t0);
    m.triangles.emplace_back(bottom, b1, b0);
    m.triangles.emplace_back(bottom + 1, t0, t1);
  }
  return m;
}

TriangleMesh makeBoxMesh(const Vec3& size) {
  TriangleMesh m;
  m.source = "<generated box>";
  const Vec3 h = 0.5 * size;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f) m.triangles.emplace_back(t[0], t[1], t[2]);
  return m;
}

}  // namespace coplan

namespace Assimp {
// Debian's assimp 5.2 is built with ASSIMP_BUILD_DEBUG, so a failed internal ai_assert (reached
// by some malformed files) would abort the process. This definition interposes the library's
// and turns the failure into an exception, which loadMesh reports as a ModelError.
void aiAssertViolation(const char* failedExpression, const char* file, int line) {
  throw std::runtime_error(std::string("assimp internal check failed: ") + failedExpression + " (" + file + ":" +
                           std::to_string(line) + ")");
}
}  // namespace Assimp
