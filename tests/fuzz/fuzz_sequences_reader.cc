// libFuzzer target: the sequences reader on files whose structure the fuzzer chooses (issue 12). The bytes
// pick, for every attribute the reader looks at, whether it is there and how it is stored (fixed or
// variable-length string, integer, double, an array of them) and, per sequence, each array's shape and
// element type; the file is written with the HDF5 library and read back through SequencesReader. A
// malformed file must end in a dcuprl::Error naming it; anything else (a crash, another exception, a
// sanitizer report) is a bug. Fuzzing HDF5's own parser on corrupt bytes is not the point: that is the
// library's job, and it is not robust against it.
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/sequences_io.h"
#include "fuzz_input.h"

using dcuprl::fuzz::FuzzInput;

namespace {

void write_string_attr(hid_t obj, const char* name, const std::string& value, bool variable) {
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_cset(type, H5T_CSET_UTF8);
  hid_t space = H5Screate(H5S_SCALAR);
  if (variable) {
    H5Tset_size(type, H5T_VARIABLE);
    const char* p = value.c_str();
    hid_t a = H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, type, &p);
    H5Aclose(a);
  } else {
    H5Tset_size(type, value.size() + 1);
    hid_t a = H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, type, value.c_str());
    H5Aclose(a);
  }
  H5Sclose(space);
  H5Tclose(type);
}

void write_number_attr(hid_t obj, const char* name, const std::vector<double>& values, bool integer, bool as_array) {
  const hsize_t n = values.size();
  hid_t space = as_array ? H5Screate_simple(1, &n, nullptr) : H5Screate(H5S_SCALAR);
  hid_t mem = integer ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE;
  hid_t a = H5Acreate2(obj, name, integer ? H5T_STD_I64LE : H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT);
  if (integer) {
    std::vector<int64_t> v;
    for (double x : values) v.push_back(std::isfinite(x) && std::fabs(x) < 9e18 ? static_cast<int64_t>(x) : -1);
    H5Awrite(a, mem, v.data());
  } else {
    H5Awrite(a, mem, values.data());
  }
  H5Aclose(a);
  H5Sclose(space);
}

// An attribute the reader expects: absent, or stored one of several ways, holding its expected value or
// one the fuzzer made.
void write_attr(FuzzInput& in, hid_t obj, const char* name, const std::string& good_text, std::vector<double> good_numbers) {
  const uint8_t how = in.byte() % 8;
  const bool keep_value = in.byte() % 4 != 0;
  std::string text = keep_value ? good_text : in.text(40);
  std::vector<double> numbers = good_numbers;
  if (!keep_value) {
    numbers.resize(in.byte() % 12);
    for (double& v : numbers) v = in.byte() % 2 ? in.real() : static_cast<double>(static_cast<int8_t>(in.byte()));
  }
  if (numbers.empty()) numbers.push_back(0);
  switch (how) {
    case 0: return;  // absent
    case 1: write_string_attr(obj, name, text, false); return;
    case 2: write_string_attr(obj, name, text, true); return;
    case 3: write_number_attr(obj, name, {numbers[0]}, true, false); return;
    case 4: write_number_attr(obj, name, {numbers[0]}, false, false); return;
    case 5: write_number_attr(obj, name, numbers, true, true); return;
    case 6: write_number_attr(obj, name, numbers, false, true); return;
    default:  // the expected kind
      if (!good_text.empty()) write_string_attr(obj, name, text, in.byte() % 2);
      else write_number_attr(obj, name, numbers, false, numbers.size() > 1);
  }
}

void write_array(FuzzInput& in, hid_t group, const char* name, std::vector<hsize_t> dims) {
  if (in.byte() % 8 == 0) return;  // absent
  if (in.byte() % 3 == 0) {        // another shape
    dims.resize(in.byte() % 5);
    for (hsize_t& d : dims) d = in.byte() % 9;
  }
  static const hid_t types[] = {H5T_NATIVE_UINT8, H5T_NATIVE_FLOAT, H5T_NATIVE_DOUBLE, H5T_NATIVE_INT32, H5T_NATIVE_INT8};
  const hid_t type = types[in.byte() % 5];
  hsize_t elements = 1;
  for (hsize_t d : dims) elements *= d;
  if (elements > (1u << 22)) return;
  hid_t space = dims.empty() ? H5Screate(H5S_SCALAR) : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  hid_t ds = H5Dcreate2(group, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  std::vector<uint8_t> bytes(std::max<hsize_t>(elements, 1) * 8);
  for (size_t i = 0; i < bytes.size() && i < 64; ++i) bytes[i] = in.byte();
  if (ds >= 0) {
    H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
    H5Dclose(ds);
  }
  H5Sclose(space);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/dcuprl_fuzz_sequences_" + std::to_string(::getpid()) + ".h5";
  FuzzInput in(data, size);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) return 0;
  const std::vector<double> K = {80, 0, 80, 0, 80, 64, 0, 0, 1};
  const hsize_t W = 1 + in.byte() % 4, H = 1 + in.byte() % 4;
  write_attr(in, file, "format", dcuprl::kSequencesFormat, {});
  write_attr(in, file, "version", "", {1});
  write_attr(in, file, "camera_K", "", K);
  write_attr(in, file, "image_width", "", {static_cast<double>(W)});
  write_attr(in, file, "image_height", "", {static_cast<double>(H)});
  write_attr(in, file, "dt", "", {0.2});
  write_attr(in, file, "far_m", "", {100});
  write_attr(in, file, "config", "{}", {});
  write_attr(in, file, "created_by", "fuzz", {});
  for (int s = in.byte() % 3; s > 0; --s) {
    char name[32];
    std::snprintf(name, sizeof name, "seq_%06d", in.byte() % 4);
    hid_t g = H5Gcreate2(file, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0) continue;
    const hsize_t T = in.byte() % 4;
    write_attr(in, g, "seed", "", {7});
    write_attr(in, g, "world", "stage1", {});
    write_attr(in, g, "world_sha256", "00", {});
    write_attr(in, g, "terminated_by", "length", {});
    if (in.byte() % 2) {
      write_attr(in, g, "camera_K", "", K);
      write_attr(in, g, "image_width", "", {static_cast<double>(W)});
      write_attr(in, g, "image_height", "", {static_cast<double>(H)});
    }
    write_array(in, g, "clearance", {T});
    write_array(in, g, "rgb", {T, H, W, 3});
    write_array(in, g, "depth", {T, H, W});
    write_array(in, g, "pose", {T, 7});
    write_array(in, g, "action", {T, 2});
    H5Gclose(g);
  }
  H5Fclose(file);
  try {
    dcuprl::SequencesReader reader(path);
    for (const std::string& name : reader.names()) {
      const dcuprl::Sequence seq = reader.read(name);
      std::vector<uint8_t> rgb(seq.width * seq.height * 3);
      std::vector<float> depth(seq.width * seq.height);
      for (size_t t = 0; t < reader.frames(name); ++t) {
        reader.read_rgb_frame(name, t, rgb.data());
        reader.read_depth_frame(name, t, depth.data());
      }
      reader.read_poses(name);
    }
  } catch (const dcuprl::Error&) {
    // a named error: what a malformed file must give
  }
  return 0;
}
