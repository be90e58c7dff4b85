#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include "mesh/gltf_io.h"

#include "util/atomic_file.h"
#include "util/error.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <tiny_gltf.h>

namespace eogs::mesh {
namespace {

template <typename T>
void Append(std::vector<unsigned char>& buffer, const T* data, std::size_t count) {
  const std::size_t offset = buffer.size();
  buffer.resize(offset + count * sizeof(T));
  std::memcpy(buffer.data() + offset, data, count * sizeof(T));
}

int AddView(tinygltf::Model& model, std::size_t offset, std::size_t length, int target) {
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = offset;
  view.byteLength = length;
  view.target = target;
  model.bufferViews.push_back(view);
  return static_cast<int>(model.bufferViews.size()) - 1;
}

int AddAccessor(tinygltf::Model& model, int view, int component, std::size_t count, int type) {
  tinygltf::Accessor accessor;
  accessor.bufferView = view;
  accessor.componentType = component;
  accessor.count = count;
  accessor.type = type;
  model.accessors.push_back(accessor);
  return static_cast<int>(model.accessors.size()) - 1;
}

Eigen::Vector3f ToGltf(const Eigen::Vector3d& utm, const Eigen::Vector3d& origin) {
  const Eigen::Vector3d d = utm - origin;
  return Eigen::Vector3f(
      static_cast<float>(d.x()), static_cast<float>(d.z()), static_cast<float>(-d.y()));
}

}  // namespace

Eigen::Vector3d GltfOrigin(const TriangleMesh& mesh) {
  if (mesh.vertices.empty()) return Eigen::Vector3d::Zero();
  Eigen::Vector3d lo = mesh.vertices.front(), hi = lo;
  for (const Eigen::Vector3d& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return (0.5 * (lo + hi)).array().round().matrix();
}

void WriteGlb(const std::string& path, const GeoMesh& geo) {
  const TriangleMesh& mesh = geo.mesh;
  const Eigen::Vector3d origin = GltfOrigin(mesh);
  const std::vector<Eigen::Vector3d> normals = VertexNormals(mesh);
  std::vector<float> positions, gl_normals, colors;
  std::vector<std::uint32_t> indices;
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3f p = ToGltf(mesh.vertices[i], origin);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    positions.insert(positions.end(), {p.x(), p.y(), p.z()});
    Eigen::Vector3f n(static_cast<float>(normals[i].x()),
                      static_cast<float>(normals[i].z()),
                      static_cast<float>(-normals[i].y()));
    // Unit length in float (the validator checks it); an isolated vertex gets "up".
    n = n.norm() > 0 ? Eigen::Vector3f(n.normalized()) : Eigen::Vector3f(0, 1, 0);
    gl_normals.insert(gl_normals.end(), {n.x(), n.y(), n.z()});
    if (!mesh.colors.empty()) {
      const Eigen::Vector3f c = mesh.colors[i].cwiseMax(0.0f).cwiseMin(1.0f);
      colors.insert(colors.end(), {c.x(), c.y(), c.z()});
    }
  }
  for (const Eigen::Vector3i& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) indices.push_back(static_cast<std::uint32_t>(f[k]));
  }

  tinygltf::Model model;
  tinygltf::Buffer buffer;
  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  const std::size_t nv = mesh.vertices.size();
  auto add = [&](const auto& data, int component, int type, int target, std::size_t count) {
    const std::size_t offset = buffer.data.size();
    Append(buffer.data, data.data(), data.size());
    const int view = AddView(model, offset, buffer.data.size() - offset, target);
    return AddAccessor(model, view, component, count, type);
  };
  const int pos = add(positions,
                      TINYGLTF_COMPONENT_TYPE_FLOAT,
                      TINYGLTF_TYPE_VEC3,
                      TINYGLTF_TARGET_ARRAY_BUFFER,
                      nv);
  model.accessors[pos].minValues = {lo.x(), lo.y(), lo.z()};
  model.accessors[pos].maxValues = {hi.x(), hi.y(), hi.z()};
  primitive.attributes["POSITION"] = pos;
  primitive.attributes["NORMAL"] = add(gl_normals,
                                       TINYGLTF_COMPONENT_TYPE_FLOAT,
                                       TINYGLTF_TYPE_VEC3,
                                       TINYGLTF_TARGET_ARRAY_BUFFER,
                                       nv);
  if (!colors.empty()) {
    primitive.attributes["COLOR_0"] = add(colors,
                                          TINYGLTF_COMPONENT_TYPE_FLOAT,
                                          TINYGLTF_TYPE_VEC3,
                                          TINYGLTF_TARGET_ARRAY_BUFFER,
                                          nv);
  }
  primitive.indices = add(indices,
                          TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                          TINYGLTF_TYPE_SCALAR,
                          TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER,
                          indices.size());
  model.buffers.push_back(buffer);

  tinygltf::Material material;
  material.name = "surface";
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.doubleSided = true;
  model.materials.push_back(material);
  primitive.material = 0;
  tinygltf::Mesh gl_mesh;
  gl_mesh.name = "surface";
  gl_mesh.primitives.push_back(primitive);
  model.meshes.push_back(gl_mesh);
  tinygltf::Node node;
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  model.asset.version = "2.0";
  model.asset.generator = "eogs";
  tinygltf::Value::Object extras;
  extras["origin_utm"] = tinygltf::Value(tinygltf::Value::Array{
      tinygltf::Value(origin.x()), tinygltf::Value(origin.y()), tinygltf::Value(origin.z())});
  extras["epsg"] = tinygltf::Value(geo.epsg);
  extras["axes"] = tinygltf::Value(std::string(kGltfAxes));
  extras["height_reference"] = tinygltf::Value(std::string("WGS 84 ellipsoid"));
  model.asset.extras = tinygltf::Value(extras);

  std::ostringstream stream;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, stream, false, true)) {
    throw IoError("mesh: cannot encode glTF for '" + path + "'");
  }
  nlohmann::json sidecar = {{"mesh", std::filesystem::path(path).filename().string()},
                            {"origin_utm", {origin.x(), origin.y(), origin.z()}},
                            {"epsg", geo.epsg},
                            {"crs", "EPSG:" + std::to_string(geo.epsg)},
                            {"axes", kGltfAxes},
                            {"height_reference", "WGS 84 ellipsoid"},
                            {"units", "metre"}};
  util::WriteFileAtomically(path, stream.str());
  util::WriteFileAtomically(path + ".json", sidecar.dump(2) + "\n");
}

GeoMesh ReadGlb(const std::string& path) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  if (!loader.LoadBinaryFromFile(&model, &err, &warn, path)) {
    throw InputError("mesh: cannot read glTF; " + err + " [" + path + "]");
  }
  const tinygltf::Value& extras = model.asset.extras;
  if (!extras.Has("origin_utm") || !extras.Has("epsg") || model.meshes.size() != 1) {
    throw InputError(
        "mesh: glTF without eogs georeferencing; expected asset.extras.origin_utm "
        "and epsg [" +
        path + "]");
  }
  Eigen::Vector3d origin;
  for (int k = 0; k < 3; ++k) origin[k] = extras.Get("origin_utm").Get(k).GetNumberAsDouble();
  GeoMesh geo;
  geo.epsg = extras.Get("epsg").GetNumberAsInt();
  const tinygltf::Primitive& primitive = model.meshes[0].primitives.at(0);
  auto data_of = [&](int accessor_index) {
    const tinygltf::Accessor& a = model.accessors.at(accessor_index);
    const tinygltf::BufferView& v = model.bufferViews.at(a.bufferView);
    return std::make_pair(model.buffers.at(v.buffer).data.data() + v.byteOffset + a.byteOffset,
                          a.count);
  };
  const auto [pos, nv] = data_of(primitive.attributes.at("POSITION"));
  for (std::size_t i = 0; i < nv; ++i) {
    float p[3];
    std::memcpy(p, pos + i * 12, 12);
    geo.mesh.vertices.push_back(origin + Eigen::Vector3d(p[0], -static_cast<double>(p[2]), p[1]));
  }
  const auto [idx, ni] = data_of(primitive.indices);
  for (std::size_t i = 0; i + 2 < ni; i += 3) {
    std::uint32_t f[3];
    std::memcpy(f, idx + i * 4, 12);
    geo.mesh.faces.emplace_back(f[0], f[1], f[2]);
  }
  return geo;
}

}  // namespace eogs::mesh
