#include "depth_train/adam_file.h"

#include <torch/optim/adam.h>
#include <torch/serialize.h>

#include "core/error.h"
#include "depth_train/torch_file.h"

namespace dcuprl {
namespace {

constexpr const char* kFormat = "dcuprl.adam";

std::string key_of(const torch::Tensor& p) { return c10::guts::to_string(p.unsafeGetTensorImpl()); }

}  // namespace

void save_adam(const torch::optim::Adam& adam, const std::string& path) {
  torch::serialize::OutputArchive archive;
  archive.write("format", c10::IValue(std::string(kFormat)));
  archive.write("version", c10::IValue(int64_t{1}));
  const auto& groups = adam.param_groups();
  archive.write("groups", c10::IValue(static_cast<int64_t>(groups.size())));
  for (size_t g = 0; g < groups.size(); ++g) {
    const auto& o = static_cast<const torch::optim::AdamOptions&>(groups[g].options());
    const std::string G = "g" + std::to_string(g) + ".";
    archive.write(G + "params", c10::IValue(static_cast<int64_t>(groups[g].params().size())));
    archive.write(G + "lr", c10::IValue(o.lr()));
    archive.write(G + "beta1", c10::IValue(std::get<0>(o.betas())));
    archive.write(G + "beta2", c10::IValue(std::get<1>(o.betas())));
    archive.write(G + "eps", c10::IValue(o.eps()));
    archive.write(G + "weight_decay", c10::IValue(o.weight_decay()));
    archive.write(G + "amsgrad", c10::IValue(o.amsgrad()));
    for (size_t i = 0; i < groups[g].params().size(); ++i) {
      const std::string P = G + "p" + std::to_string(i) + ".";
      const auto it = adam.state().find(key_of(groups[g].params()[i]));
      archive.write(P + "has_state", c10::IValue(it != adam.state().end()));
      if (it == adam.state().end()) continue;
      const auto& s = static_cast<const torch::optim::AdamParamState&>(*it->second);
      archive.write(P + "step", c10::IValue(s.step()));
      archive.write(P + "exp_avg", s.exp_avg(), true);
      archive.write(P + "exp_avg_sq", s.exp_avg_sq(), true);
      archive.write(P + "has_max", c10::IValue(s.max_exp_avg_sq().defined()));
      if (s.max_exp_avg_sq().defined()) archive.write(P + "max_exp_avg_sq", s.max_exp_avg_sq(), true);
    }
  }
  save_torch_archive(archive, path);
}

void clear_adam_state(torch::optim::Adam& adam, const std::vector<at::Tensor>& params) {
  for (const at::Tensor& p : params) adam.state().erase(key_of(p));
}

void load_adam(torch::optim::Adam& adam, const std::string& path, const c10::Device& device) {
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path, device);
  } catch (const c10::Error& e) {
    throw InputError(path + ": not a LibTorch archive: " + std::string(e.what_without_backtrace()).substr(0, 200));
  }
  c10::IValue format;
  if (!archive.try_read("format", format)) {
    torch::load(adam, path, device);  // LibTorch's own optimizer archive, as files before this one were
    return;
  }
  if (!format.isString() || format.toStringRef() != kFormat) throw InputError(path + ": format: not " + std::string(kFormat));
  auto read = [&](const std::string& key) {
    c10::IValue v;
    if (!archive.try_read(key, v)) throw InputError(path + ": " + key + ": missing");
    return v;
  };
  auto& groups = adam.param_groups();
  if (read("groups").toInt() != static_cast<int64_t>(groups.size())) {
    throw InputError(path + ": groups: " + std::to_string(read("groups").toInt()) + " parameter groups, the optimizer has " +
                     std::to_string(groups.size()));
  }
  for (size_t g = 0; g < groups.size(); ++g) {
    const std::string G = "g" + std::to_string(g) + ".";
    auto& params = groups[g].params();
    if (read(G + "params").toInt() != static_cast<int64_t>(params.size())) {
      throw InputError(path + ": " + G + "params: " + std::to_string(read(G + "params").toInt()) + " parameters, the optimizer has " +
                       std::to_string(params.size()));
    }
    auto& o = static_cast<torch::optim::AdamOptions&>(groups[g].options());
    o.lr(read(G + "lr").toDouble());
    o.betas(std::make_tuple(read(G + "beta1").toDouble(), read(G + "beta2").toDouble()));
    o.eps(read(G + "eps").toDouble());
    o.weight_decay(read(G + "weight_decay").toDouble());
    o.amsgrad(read(G + "amsgrad").toBool());
    for (size_t i = 0; i < params.size(); ++i) {
      const std::string P = G + "p" + std::to_string(i) + ".";
      adam.state().erase(key_of(params[i]));
      if (!read(P + "has_state").toBool()) continue;
      auto s = std::make_unique<torch::optim::AdamParamState>();
      s->step(read(P + "step").toInt());
      // A fresh tensor each: read() into a defined tensor replaces its storage in place.
      auto tensor = [&](const std::string& name) {
        torch::Tensor t;
        archive.read(P + name, t, true);
        if (!t.sizes().equals(params[i].sizes())) throw InputError(path + ": " + P + name + ": shape does not match its parameter");
        return t;
      };
      s->exp_avg(tensor("exp_avg"));
      s->exp_avg_sq(tensor("exp_avg_sq"));
      if (read(P + "has_max").toBool()) s->max_exp_avg_sq(tensor("max_exp_avg_sq"));
      adam.state()[key_of(params[i])] = std::move(s);
    }
  }
}

}  // namespace dcuprl
