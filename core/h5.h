// Thin RAII layer over the HDF5 C API. Every failure is an exception naming the file and the object, never
// HDF5's own error stack on stderr. Debian's HDF5 is the serial build and not thread-safe: call this from
// one thread only.
#pragma once
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

namespace dcuprl::h5 {

class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*closer)(hid_t)) : id_(id), closer_(closer) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      closer_ = o.closer_;
      o.id_ = -1;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t id() const { return id_; }
  hid_t release() {
    hid_t id = id_;
    id_ = -1;
    return id;
  }
  void reset() {
    if (id_ >= 0 && closer_) closer_(id_);
    id_ = -1;
  }

 private:
  hid_t id_ = -1;
  herr_t (*closer_)(hid_t) = nullptr;
};

class File {
 public:
  static File create(const std::string& path);     // truncates
  static File open_read(const std::string& path);  // InputError when missing, truncated or not HDF5
  hid_t id() const { return handle_.id(); }
  const std::string& path() const { return path_; }
  void close();  // flushes; errors are RunError

 private:
  Handle handle_;
  std::string path_;
};

Handle create_group(hid_t parent, const std::string& name, const std::string& context);
Handle open_group(hid_t parent, const std::string& name, const std::string& context);
std::vector<std::string> child_names(hid_t group, const std::string& context);  // sorted

bool has_attr(hid_t obj, const std::string& name);
void write_attr(hid_t obj, const std::string& name, const std::string& value);
void write_attr(hid_t obj, const std::string& name, int64_t value);
void write_attr(hid_t obj, const std::string& name, double value);
void write_attr(hid_t obj, const std::string& name, const std::vector<double>& values);
// Readers throw InputError "<context>: attribute <name> ..." when it is missing or of another type. A value
// may be a scalar or a one-element array; strings fixed or variable length, ASCII or UTF-8 (h5py's default);
// integers of any width and sign, or integral floats; numbers of any integer or float type.
std::string read_attr_string(hid_t obj, const std::string& name, const std::string& context);
int64_t read_attr_int(hid_t obj, const std::string& name, const std::string& context);
double read_attr_double(hid_t obj, const std::string& name, const std::string& context);
std::vector<double> read_attr_doubles(hid_t obj, const std::string& name, const std::string& context);

// Checks the root attributes format and version of a project file; InputError names the file, the expected
// and the found value ("what": e.g. "a sequences file", for a file without any format).
void check_format(hid_t root, const std::string& path, const std::string& format, int64_t version,
                  const std::string& what);

struct WriteOptions {
  std::vector<hsize_t> chunk;  // empty: contiguous
  int deflate_level = 0;       // 0: no compression
  bool shuffle = false;
};

template <class T>
void write_dataset(hid_t parent, const std::string& name, const T* data, const std::vector<hsize_t>& dims,
                   const WriteOptions& options, const std::string& context);

std::vector<hsize_t> dataset_dims(hid_t parent, const std::string& name, const std::string& context);

// InputError "<context>/<name>: shape ..., expected ..." or "... element type is not ..." unless the dataset
// has exactly these dimensions and elements of this kind (checked before a read trusts a header's sizes).
enum class ElementKind { uint8, floating };
void check_dataset(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims, ElementKind kind,
                   const std::string& context);

template <class T>
std::vector<T> read_dataset(hid_t parent, const std::string& name, std::vector<hsize_t>* dims,
                            const std::string& context);

// Reads rows [first, first + count) along the first dimension into out (row_elements values each).
template <class T>
void read_rows(hid_t parent, const std::string& name, hsize_t first, hsize_t count, T* out, const std::string& context);

// Copies an object (group with everything in it) between files without decompressing chunks.
void copy_object(hid_t src_parent, const std::string& src_name, hid_t dst_parent, const std::string& dst_name,
                 const std::string& context);

}  // namespace dcuprl::h5
