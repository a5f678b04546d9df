#include "core/h5.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/error.h"

namespace dcuprl::h5 {
namespace {

void silence_hdf5() {
  static bool done = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
}

template <class T>
hid_t native_type();
template <>
hid_t native_type<uint8_t>() { return H5T_NATIVE_UINT8; }
template <>
hid_t native_type<float>() { return H5T_NATIVE_FLOAT; }
template <>
hid_t native_type<double>() { return H5T_NATIVE_DOUBLE; }
template <>
hid_t native_type<int64_t>() { return H5T_NATIVE_INT64; }
template <>
hid_t native_type<int8_t>() { return H5T_NATIVE_INT8; }

void check(herr_t status, const std::string& what) {
  if (status < 0) throw RunError(what);
}

Handle open_attr(hid_t obj, const std::string& name, const std::string& context) {
  if (!has_attr(obj, name)) throw InputError(context + ": attribute '" + name + "' is missing");
  Handle attr(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose);
  if (attr.id() < 0) throw InputError(context + ": attribute '" + name + "' cannot be read");
  return attr;
}

}  // namespace

File File::create(const std::string& path) {
  silence_hdf5();
  File f;
  f.path_ = path;
  f.handle_ = Handle(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  if (f.handle_.id() < 0) throw RunError(path + ": cannot create HDF5 file");
  return f;
}

File File::open_read(const std::string& path) {
  silence_hdf5();
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such file");
  if (H5Fis_hdf5(path.c_str()) <= 0) throw InputError(path + ": not an HDF5 file");
  File f;
  f.path_ = path;
  f.handle_ = Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (f.handle_.id() < 0) throw InputError(path + ": cannot open HDF5 file (truncated or corrupt?)");
  return f;
}

void File::close() {
  if (handle_.id() < 0) return;
  check(H5Fflush(handle_.id(), H5F_SCOPE_GLOBAL), path_ + ": flush failed");
  check(H5Fclose(handle_.release()), path_ + ": close failed");
}

Handle create_group(hid_t parent, const std::string& name, const std::string& context) {
  // No modification times in object headers: the same data gives the same bytes (and sha256).
  Handle gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
  H5Pset_obj_track_times(gcpl.id(), false);
  Handle g(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, gcpl.id(), H5P_DEFAULT), H5Gclose);
  if (g.id() < 0) throw RunError(context + ": cannot create group " + name);
  return g;
}

Handle open_group(hid_t parent, const std::string& name, const std::string& context) {
  if (H5Lexists(parent, name.c_str(), H5P_DEFAULT) <= 0) throw InputError(context + ": group " + name + " is missing");
  Handle g(H5Gopen2(parent, name.c_str(), H5P_DEFAULT), H5Gclose);
  if (g.id() < 0) throw InputError(context + ": cannot open group " + name);
  return g;
}

std::vector<std::string> child_names(hid_t group, const std::string& context) {
  H5G_info_t info;
  if (H5Gget_info(group, &info) < 0) throw InputError(context + ": cannot list group");
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    ssize_t len = H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (len < 0) throw InputError(context + ": cannot read a link name");
    std::string name(static_cast<size_t>(len), '\0');
    H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size() + 1, H5P_DEFAULT);
    names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

bool has_attr(hid_t obj, const std::string& name) { return H5Aexists(obj, name.c_str()) > 0; }

void write_attr(hid_t obj, const std::string& name, const std::string& value) {
  if (has_attr(obj, name)) H5Adelete(obj, name.c_str());
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.id(), std::max<size_t>(1, value.size()));
  H5Tset_strpad(type.id(), H5T_STR_NULLPAD);
  H5Tset_cset(type.id(), H5T_CSET_UTF8);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(obj, name.c_str(), type.id(), space.id(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (attr.id() < 0) throw RunError("cannot create attribute " + name);
  const std::string padded = value.empty() ? std::string(1, '\0') : value;
  check(H5Awrite(attr.id(), type.id(), padded.data()), "cannot write attribute " + name);
}

template <class T>
static void write_scalar_attr(hid_t obj, const std::string& name, T value) {
  if (has_attr(obj, name)) H5Adelete(obj, name.c_str());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(obj, name.c_str(), native_type<T>(), space.id(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (attr.id() < 0) throw RunError("cannot create attribute " + name);
  check(H5Awrite(attr.id(), native_type<T>(), &value), "cannot write attribute " + name);
}

void write_attr(hid_t obj, const std::string& name, int64_t value) { write_scalar_attr(obj, name, value); }
void write_attr(hid_t obj, const std::string& name, double value) { write_scalar_attr(obj, name, value); }

void write_attr(hid_t obj, const std::string& name, const std::vector<double>& values) {
  if (has_attr(obj, name)) H5Adelete(obj, name.c_str());
  hsize_t n = values.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle attr(H5Acreate2(obj, name.c_str(), H5T_NATIVE_DOUBLE, space.id(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (attr.id() < 0) throw RunError("cannot create attribute " + name);
  check(H5Awrite(attr.id(), H5T_NATIVE_DOUBLE, values.data()), "cannot write attribute " + name);
}

namespace {

// Elements in an attribute's dataspace: 1 for a scalar, the product of the extents for an array.
hssize_t attr_points(hid_t attr) {
  Handle space(H5Aget_space(attr), H5Sclose);
  return H5Sget_simple_extent_npoints(space.id());
}

// A value may be stored as a scalar or as a one-element array (both are legal HDF5; h5py and MATLAB write
// either); more or fewer elements are an error naming the attribute.
void expect_one_value(hid_t attr, const std::string& name, const std::string& context) {
  const hssize_t n = attr_points(attr);
  if (n != 1) throw InputError(context + ": attribute '" + name + "' holds " + std::to_string(n) + " values, expected one");
}

}  // namespace

std::string read_attr_string(hid_t obj, const std::string& name, const std::string& context) {
  Handle attr = open_attr(obj, name, context);
  Handle type(H5Aget_type(attr.id()), H5Tclose);
  if (H5Tget_class(type.id()) != H5T_STRING) throw InputError(context + ": attribute '" + name + "' is not a string");
  expect_one_value(attr.id(), name, context);
  if (H5Tis_variable_str(type.id()) > 0) {  // h5py's default: variable length, UTF-8
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.id(), H5T_VARIABLE);
    H5Tset_cset(mem.id(), H5Tget_cset(type.id()));  // HDF5 converts between character sets by refusing
    char* text = nullptr;
    check(H5Aread(attr.id(), mem.id(), &text), context + ": cannot read attribute " + name);
    std::string out = text ? text : "";
    H5free_memory(text);
    return out;
  }
  Handle mem(H5Tcopy(type.id()), H5Tclose);
  const size_t size = H5Tget_size(type.id());
  std::string out(size, '\0');
  check(H5Aread(attr.id(), mem.id(), out.data()), context + ": cannot read attribute " + name);
  out.resize(std::strlen(out.c_str()));  // null-terminated or null-padded
  if (H5Tget_strpad(type.id()) == H5T_STR_SPACEPAD) out.erase(out.find_last_not_of(' ') + 1);
  return out;
}

int64_t read_attr_int(hid_t obj, const std::string& name, const std::string& context) {
  Handle attr = open_attr(obj, name, context);
  Handle type(H5Aget_type(attr.id()), H5Tclose);
  const H5T_class_t cls = H5Tget_class(type.id());
  if (cls != H5T_INTEGER && cls != H5T_FLOAT) throw InputError(context + ": attribute '" + name + "' is not an integer");
  expect_one_value(attr.id(), name, context);
  if (cls == H5T_FLOAT) {  // 3.0 is the integer 3; 2.5 is not an integer
    double value = 0;
    check(H5Aread(attr.id(), H5T_NATIVE_DOUBLE, &value), context + ": cannot read attribute " + name);
    if (!(std::abs(value) < 9e15) || std::floor(value) != value) {
      char text[64];
      std::snprintf(text, sizeof(text), "%.17g", value);
      throw InputError(context + ": attribute '" + name + "' is " + text + ", not an integer");
    }
    return static_cast<int64_t>(value);
  }
  int64_t value = 0;
  check(H5Aread(attr.id(), H5T_NATIVE_INT64, &value), context + ": cannot read attribute " + name + " (out of range?)");
  return value;
}

double read_attr_double(hid_t obj, const std::string& name, const std::string& context) {
  Handle attr = open_attr(obj, name, context);
  Handle type(H5Aget_type(attr.id()), H5Tclose);
  H5T_class_t cls = H5Tget_class(type.id());
  if (cls != H5T_FLOAT && cls != H5T_INTEGER) throw InputError(context + ": attribute '" + name + "' is not a number");
  expect_one_value(attr.id(), name, context);
  double value = 0;
  check(H5Aread(attr.id(), H5T_NATIVE_DOUBLE, &value), context + ": cannot read attribute " + name);
  return value;
}

std::vector<double> read_attr_doubles(hid_t obj, const std::string& name, const std::string& context) {
  Handle attr = open_attr(obj, name, context);
  Handle type(H5Aget_type(attr.id()), H5Tclose);
  H5T_class_t cls = H5Tget_class(type.id());
  if (cls != H5T_FLOAT && cls != H5T_INTEGER) throw InputError(context + ": attribute '" + name + "' is not numeric");
  const hssize_t n = attr_points(attr.id());
  std::vector<double> values(static_cast<size_t>(std::max<hssize_t>(0, n)));
  if (!values.empty()) check(H5Aread(attr.id(), H5T_NATIVE_DOUBLE, values.data()), context + ": cannot read attribute " + name);
  return values;
}

template <class T>
void write_dataset(hid_t parent, const std::string& name, const T* data, const std::vector<hsize_t>& dims,
                   const WriteOptions& options, const std::string& context) {
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Handle plist(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_obj_track_times(plist.id(), false);
  bool empty = std::any_of(dims.begin(), dims.end(), [](hsize_t d) { return d == 0; });
  if (!options.chunk.empty() && !empty) {
    std::vector<hsize_t> chunk = options.chunk;
    for (size_t i = 0; i < chunk.size(); ++i) chunk[i] = std::min(chunk[i], dims[i]);
    H5Pset_chunk(plist.id(), static_cast<int>(chunk.size()), chunk.data());
    if (options.shuffle) H5Pset_shuffle(plist.id());
    if (options.deflate_level > 0) H5Pset_deflate(plist.id(), static_cast<unsigned>(options.deflate_level));
  }
  Handle ds(H5Dcreate2(parent, name.c_str(), native_type<T>(), space.id(), H5P_DEFAULT, plist.id(), H5P_DEFAULT),
            H5Dclose);
  if (ds.id() < 0) throw RunError(context + ": cannot create dataset " + name);
  if (!empty) check(H5Dwrite(ds.id(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
                    context + ": cannot write dataset " + name);
}

std::vector<hsize_t> dataset_dims(hid_t parent, const std::string& name, const std::string& context) {
  if (H5Lexists(parent, name.c_str(), H5P_DEFAULT) <= 0) throw InputError(context + ": dataset '" + name + "' is missing");
  Handle ds(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (ds.id() < 0) throw InputError(context + ": cannot open dataset " + name);
  Handle space(H5Dget_space(ds.id()), H5Sclose);
  int rank = H5Sget_simple_extent_ndims(space.id());
  if (rank < 0) throw InputError(context + ": dataset " + name + " has no dataspace");
  std::vector<hsize_t> dims(static_cast<size_t>(rank));
  H5Sget_simple_extent_dims(space.id(), dims.data(), nullptr);
  return dims;
}

void check_dataset(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims, ElementKind kind,
                   const std::string& context) {
  const std::vector<hsize_t> found = dataset_dims(parent, name, context);
  auto text = [](const std::vector<hsize_t>& d) {
    std::string out;
    for (hsize_t x : d) out += (out.empty() ? "" : "x") + std::to_string(x);
    return out.empty() ? std::string("scalar") : out;
  };
  if (found != dims) throw InputError(context + "/" + name + ": shape " + text(found) + ", expected " + text(dims));
  Handle ds(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose);
  Handle type(H5Dget_type(ds.id()), H5Tclose);
  const H5T_class_t cls = H5Tget_class(type.id());
  const bool ok = kind == ElementKind::uint8
                      ? cls == H5T_INTEGER && H5Tget_size(type.id()) == 1 && H5Tget_sign(type.id()) == H5T_SGN_NONE
                      : cls == H5T_FLOAT;
  if (!ok) {
    throw InputError(context + "/" + name + ": element type is not " +
                     (kind == ElementKind::uint8 ? "8-bit unsigned integer" : "floating point"));
  }
}

template <class T>
std::vector<T> read_dataset(hid_t parent, const std::string& name, std::vector<hsize_t>* dims_out,
                            const std::string& context) {
  std::vector<hsize_t> dims = dataset_dims(parent, name, context);
  Handle ds(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose);
  size_t n = 1;
  for (hsize_t d : dims) n *= d;
  std::vector<T> values(n);
  if (n > 0 && H5Dread(ds.id(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
    throw InputError(context + ": cannot read dataset " + name + " (truncated or corrupt file?)");
  }
  if (dims_out) *dims_out = dims;
  return values;
}

template <class T>
void read_rows(hid_t parent, const std::string& name, hsize_t first, hsize_t count, T* out, const std::string& context) {
  std::vector<hsize_t> dims = dataset_dims(parent, name, context);
  if (dims.empty() || first + count > dims[0]) {
    throw InputError(context + ": dataset " + name + ": rows " + std::to_string(first) + ".." +
                     std::to_string(first + count) + " out of range");
  }
  Handle ds(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose);
  Handle file_space(H5Dget_space(ds.id()), H5Sclose);
  std::vector<hsize_t> start(dims.size(), 0), extent = dims;
  start[0] = first;
  extent[0] = count;
  H5Sselect_hyperslab(file_space.id(), H5S_SELECT_SET, start.data(), nullptr, extent.data(), nullptr);
  Handle mem_space(H5Screate_simple(static_cast<int>(extent.size()), extent.data(), nullptr), H5Sclose);
  if (H5Dread(ds.id(), native_type<T>(), mem_space.id(), file_space.id(), H5P_DEFAULT, out) < 0) {
    throw InputError(context + ": cannot read dataset " + name + " (truncated or corrupt file?)");
  }
}

#define DCUPRL_H5_TYPE(T)                                                                                 \
  template void read_rows<T>(hid_t, const std::string&, hsize_t, hsize_t, T*, const std::string&);       \
  template void write_dataset<T>(hid_t, const std::string&, const T*, const std::vector<hsize_t>&,       \
                                 const WriteOptions&, const std::string&);                               \
  template std::vector<T> read_dataset<T>(hid_t, const std::string&, std::vector<hsize_t>*, const std::string&);
DCUPRL_H5_TYPE(uint8_t)
DCUPRL_H5_TYPE(int8_t)
DCUPRL_H5_TYPE(float)
DCUPRL_H5_TYPE(double)
DCUPRL_H5_TYPE(int64_t)
#undef DCUPRL_H5_TYPE

void copy_object(hid_t src_parent, const std::string& src_name, hid_t dst_parent, const std::string& dst_name,
                 const std::string& context) {
  if (H5Ocopy(src_parent, src_name.c_str(), dst_parent, dst_name.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0) {
    throw RunError(context + ": cannot copy " + src_name);
  }
}

void check_format(hid_t root, const std::string& path, const std::string& format, int64_t version,
                  const std::string& what) {
  if (!has_attr(root, "format")) {
    throw InputError(path + ": attribute 'format' is missing: expected format \"" + format + "\" (not " + what + ")");
  }
  const std::string found = read_attr_string(root, "format", path);
  if (found != format) throw InputError(path + ": format is \"" + found + "\", expected \"" + format + "\"");
  const int64_t v = read_attr_int(root, "version", path);
  if (v != version) {
    throw InputError(path + ": " + format + " version is " + std::to_string(v) + ", expected " + std::to_string(version));
  }
}

}  // namespace dcuprl::h5
