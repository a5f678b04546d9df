// dataset_merge: joins sequences files (e.g. the shards of one collect) into one, copying the compressed
// chunks as they are. Sequence names are global indices, so shards never clash; a clash is an error.
#include <cstdio>
#include <memory>
#include <set>

#include "core/atomic_file.h"
#include "core/disk_space.h"
#include "core/cli.h"
#include "core/error.h"
#include "core/sequences_io.h"

using namespace dcuprl;

int main(int argc, char** argv) {
  CLI::App app("Join sequences files (shards of one collect, or different collects) into one file.", "dataset_merge");
  std::string out;
  std::vector<std::string> inputs;
  app.add_option("--out", out, "merged file")->required();
  app.add_option("inputs", inputs, "sequences files, in order")->required();
  return run_cli(app, argc, argv, [&] {
    std::vector<std::unique_ptr<SequencesReader>> readers;
    std::set<std::string> names;
    for (const std::string& in : inputs) {
      readers.push_back(std::make_unique<SequencesReader>(in));
      for (const std::string& name : readers.back()->names()) {
        if (!names.insert(name).second) throw InputError(in + ": " + name + " is also in an earlier input");
      }
      if (readers.back()->header().config_json != readers.front()->header().config_json) {
        std::fprintf(stderr, "dataset_merge: note: %s was collected with another configuration than %s\n", in.c_str(),
                     inputs.front().c_str());
      }
    }
    require_free_space(out, total_file_size(inputs) + (1 << 20));  // HDF5 crashes copying into a full disk
    PartialFile file(out);
    {
      SequencesWriter writer(file.partial_path(), readers.front()->header(), 1);
      for (const auto& reader : readers) {
        for (const std::string& name : reader->names()) writer.copy_from(*reader, name);
      }
      writer.close();
    }
    file.commit();
    std::printf("%s: %zu sequences from %zu files\n", out.c_str(), names.size(), inputs.size());
  });
}
