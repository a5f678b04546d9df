#include "collect/asset_loader.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/error.h"

namespace dcuprl {
namespace {

std::string diffuse_texture(const aiMaterial* material, const aiScene* scene, const std::string& mesh_path,
                            std::vector<uint8_t>* embedded) {
  aiString texture;
  bool found = material->GetTexture(aiTextureType_DIFFUSE, 0, &texture) == AI_SUCCESS ||
               material->GetTexture(aiTextureType_BASE_COLOR, 0, &texture) == AI_SUCCESS;
  if (!found || texture.length == 0) return "";
  if (const aiTexture* tex = scene->GetEmbeddedTexture(texture.C_Str())) {
    if (tex->mHeight == 0) {  // compressed (PNG/JPEG) bytes
      const auto* bytes = reinterpret_cast<const uint8_t*>(tex->pcData);
      embedded->assign(bytes, bytes + tex->mWidth);
      return std::string(mesh_path) + ":" + texture.C_Str();
    }
    throw InputError(mesh_path + ": embedded uncompressed textures are not supported");
  }
  std::filesystem::path p(texture.C_Str());
  if (p.is_relative()) p = std::filesystem::path(mesh_path).parent_path() / p;
  return p.lexically_normal().string();
}

}  // namespace

std::vector<LoadedMesh> load_mesh_file(const std::string& path, const Eigen::Affine3d& world_from_file,
                                       const std::string& context) {
  if (!std::filesystem::exists(path)) throw InputError(context + ": " + path + ": mesh file is missing");
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_PreTransformVertices | aiProcess_JoinIdenticalVertices |
                aiProcess_SortByPType);
  if (!scene || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) || scene->mNumMeshes == 0) {
    // assimp leaves its error empty for a file it parsed without finding geometry.
    std::string reason = importer.GetErrorString();
    if (reason.empty()) reason = !scene ? "assimp gave no reason" : scene->mNumMeshes == 0 ? "the file holds no meshes"
                                                                                           : "the scene is incomplete";
    throw InputError(context + ": " + path + ": cannot load mesh: " + reason);
  }
  std::vector<LoadedMesh> out;
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
    const aiMesh* src = scene->mMeshes[mi];
    if (!(src->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    LoadedMesh loaded;
    TriangleMesh& m = loaded.mesh;
    m.positions.reserve(src->mNumVertices);
    for (unsigned v = 0; v < src->mNumVertices; ++v) {
      const aiVector3D& p = src->mVertices[v];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) ||
          std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}) > 1e6f) {
        throw InputError(context + ": " + path + ": mesh " + std::to_string(mi) + " vertex " + std::to_string(v) +
                         ": coordinates must be finite and within 1e6, found (" + std::to_string(p.x) + ", " +
                         std::to_string(p.y) + ", " + std::to_string(p.z) + ")");
      }
      m.positions.push_back((world_from_file * Eigen::Vector3d(p.x, p.y, p.z)).cast<float>());
      if (src->HasTextureCoords(0)) {
        const aiVector3D& uv = src->mTextureCoords[0][v];
        if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) {
          throw InputError(context + ": " + path + ": mesh " + std::to_string(mi) + " vertex " + std::to_string(v) +
                           ": texture coordinates must be finite, found (" + std::to_string(uv.x) + ", " +
                           std::to_string(uv.y) + ")");
        }
        m.uvs.emplace_back(uv.x, uv.y);
      }
    }
    for (unsigned f = 0; f < src->mNumFaces; ++f) {
      const aiFace& face = src->mFaces[f];
      if (face.mNumIndices != 3) continue;
      m.triangles.push_back({face.mIndices[0], face.mIndices[1], face.mIndices[2]});
    }
    if (src->mMaterialIndex < scene->mNumMaterials) {
      const aiMaterial* material = scene->mMaterials[src->mMaterialIndex];
      aiColor4D color;
      if (material->Get(AI_MATKEY_COLOR_DIFFUSE, color) == AI_SUCCESS) m.color = {color.r, color.g, color.b};
      loaded.texture_path = diffuse_texture(material, scene, path, &loaded.embedded_texture);
    }
    if (!m.triangles.empty()) out.push_back(std::move(loaded));
  }
  if (out.empty()) throw InputError(context + ": " + path + ": mesh file has no triangles");
  return out;
}

}  // namespace dcuprl
