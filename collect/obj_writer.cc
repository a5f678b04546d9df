#include "collect/obj_writer.h"

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"

namespace dcuprl {

void write_obj(const std::string& path, const TriangleMesh& mesh, const std::string& texture_file) {
  const std::filesystem::path obj(path);
  const std::string mtl_name = obj.stem().string() + ".mtl";
  std::ostringstream mtl;
  mtl << "newmtl surface\nKd " << mesh.color.x() << " " << mesh.color.y() << " " << mesh.color.z() << "\n";
  if (!texture_file.empty()) mtl << "map_Kd " << texture_file << "\n";
  write_file_atomically((obj.parent_path() / mtl_name).string(), mtl.str());

  std::ostringstream out;
  out << std::setprecision(7) << "# " << mesh.name << " (written by dcuprl)\nmtllib " << mtl_name << "\n";
  for (const auto& p : mesh.positions) out << "v " << p.x() << " " << p.y() << " " << p.z() << "\n";
  for (const auto& uv : mesh.uvs) out << "vt " << uv.x() << " " << uv.y() << "\n";
  out << "usemtl surface\n";
  const bool uv = !mesh.uvs.empty();
  for (const auto& t : mesh.triangles) {
    out << "f";
    for (uint32_t i : t) {
      out << " " << i + 1;
      if (uv) out << "/" << i + 1;
    }
    out << "\n";
  }
  write_file_atomically(path, out.str());
}

}  // namespace dcuprl
