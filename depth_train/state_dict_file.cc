#include "depth_train/state_dict_file.h"

#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/atomic_file.h"
#include "core/error.h"

namespace dcuprl {
namespace {

constexpr const char* kConverterHint =
    ": LibTorch cannot read this file as it is (a state_dict saved from Python keeps an OrderedDict, and "
    "files written before PyTorch 1.6 have another format); rewrite it as a plain dict of tensors with "
    "`tools/torch_weights.py IN OUT` and give OUT";

std::string without_module_prefix(const std::string& name) {
  const std::string prefix = "module.";
  return name.rfind(prefix, 0) == 0 ? name.substr(prefix.size()) : name;
}

}  // namespace

NamedTensors read_state_dict(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the weights file");
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  c10::IValue root;
  try {
    root = torch::pickle_load(bytes);
  } catch (const c10::Error&) {
    throw InputError(path + kConverterHint);
  }
  if (!root.isGenericDict()) throw InputError(path + kConverterHint);
  c10::impl::GenericDict dict = root.toGenericDict();
  for (const auto& entry : dict) {
    if (entry.key().isString() && entry.key().toStringRef() == "state_dict") {
      if (!entry.value().isGenericDict()) throw InputError(path + ": 'state_dict' is not a dict of tensors");
      dict = entry.value().toGenericDict();
      break;
    }
  }
  NamedTensors tensors;
  for (const auto& entry : dict) {
    if (!entry.key().isString()) throw InputError(path + ": a key of the state_dict is not a string");
    const std::string name = entry.key().toStringRef();
    if (!entry.value().isTensor()) throw InputError(path + ": '" + name + "' is not a tensor");
    tensors.emplace_back(without_module_prefix(name), entry.value().toTensor());
  }
  if (tensors.empty()) throw InputError(path + ": no tensors in the state_dict");
  return tensors;
}

void write_state_dict(const std::string& path, const NamedTensors& tensors,
                      const std::vector<std::pair<std::string, std::string>>& string_entries) {
  c10::impl::GenericDict state(c10::StringType::get(), c10::TensorType::get());
  for (const auto& [name, tensor] : tensors) state.insert(name, tensor.detach().cpu().contiguous());
  c10::impl::GenericDict root(c10::StringType::get(), c10::AnyType::get());
  root.insert("state_dict", state);
  for (const auto& [key, value] : string_entries) root.insert(key, value);
  const std::vector<char> bytes = torch::pickle_save(root);
  write_file_atomically(path, std::string(bytes.begin(), bytes.end()));
}

}  // namespace dcuprl
