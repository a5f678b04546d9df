#include "depth_train/frame_store.h"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/kitti_intrinsics.h"
#include "core/sequences_io.h"

namespace fs = std::filesystem;

namespace dcuprl {
namespace {

class SequencesStore : public FrameStore {
 public:
  explicit SequencesStore(const std::string& path) : reader_(path) {
    for (const std::string& name : reader_.names()) {
      StoredSequence s;
      s.name = name;
      s.frames = static_cast<int64_t>(reader_.frames(name));
      reader_.camera_of(name, &s.K, &s.width, &s.height);
      s.has_depth = true;
      s.pose = reader_.read_poses(name);
      sequences_.push_back(s);
    }
  }
  const std::string& path() const override { return reader_.path(); }
  const std::vector<StoredSequence>& sequences() const override { return sequences_; }
  void read_rgb(size_t i, int64_t t, uint8_t* rgb) const override {
    reader_.read_rgb_frame(sequences_[i].name, static_cast<size_t>(t), rgb);
  }
  void read_depth(size_t i, int64_t t, float* depth) const override {
    reader_.read_depth_frame(sequences_[i].name, static_cast<size_t>(t), depth);
  }
  double far_m() const override { return reader_.header().far_m; }

 private:
  SequencesReader reader_;
  std::vector<StoredSequence> sequences_;
};

std::set<std::string> read_list(const fs::path& file) {
  std::set<std::string> names;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (!line.empty()) names.insert(line);
  }
  return names;
}

class KittiStore : public FrameStore {
 public:
  explicit KittiStore(const std::string& path) : path_(path) {
    const fs::path root(path);
    if (!fs::exists(root / "train.txt")) throw InputError(path + ": not a KITTI-layout folder (train.txt is missing)");
    const std::set<std::string> train = read_list(root / "train.txt");
    const std::set<std::string> val = fs::exists(root / "val.txt") ? read_list(root / "val.txt") : std::set<std::string>{};
    std::set<std::string> all = train;
    all.insert(val.begin(), val.end());
    for (const std::string& name : all) {
      const fs::path dir = root / name;
      StoredSequence s;
      s.name = name;
      s.split = val.count(name) ? "val" : "train";
      const fs::path cam = dir / "cam.txt";
      std::ifstream in(cam);
      if (!in) throw InputError(cam.string() + ": intrinsics (cam.txt) are missing");
      for (double& k : s.K) {
        if (!(in >> k)) throw InputError(cam.string() + ": expected 9 numbers (a 3x3 intrinsics matrix)");
      }
      s.K = our_from_kitti_intrinsics(s.K);
      std::vector<std::string> frames;
      for (const auto& entry : fs::directory_iterator(dir)) {
        if (entry.path().extension() == ".jpg" || entry.path().extension() == ".png") frames.push_back(entry.path().string());
      }
      std::sort(frames.begin(), frames.end());
      s.frames = static_cast<int64_t>(frames.size());
      if (!frames.empty()) {
        cv::Mat first = cv::imread(frames.front(), cv::IMREAD_COLOR);
        if (first.empty()) throw InputError(frames.front() + ": not a readable image");
        s.width = first.cols;
        s.height = first.rows;
      }
      files_.push_back(std::move(frames));
      sequences_.push_back(s);
    }
  }
  const std::string& path() const override { return path_; }
  const std::vector<StoredSequence>& sequences() const override { return sequences_; }
  void read_rgb(size_t i, int64_t t, uint8_t* rgb) const override {
    const std::string& file = files_[i][static_cast<size_t>(t)];
    cv::Mat bgr = cv::imread(file, cv::IMREAD_COLOR);
    if (bgr.empty()) throw InputError(file + ": not a readable image");
    if (bgr.cols != sequences_[i].width || bgr.rows != sequences_[i].height) {
      throw InputError(file + ": frame is " + std::to_string(bgr.cols) + " x " + std::to_string(bgr.rows) +
                       ", the sequence's first frame " + std::to_string(sequences_[i].width) + " x " +
                       std::to_string(sequences_[i].height));
    }
    cv::Mat out(bgr.rows, bgr.cols, CV_8UC3, rgb);
    cv::cvtColor(bgr, out, cv::COLOR_BGR2RGB);
  }
  void read_depth(size_t, int64_t, float*) const override {
    throw InputError(path_ + ": a KITTI-layout folder has no ground-truth depth here");
  }

 private:
  std::string path_;
  std::vector<StoredSequence> sequences_;
  std::vector<std::vector<std::string>> files_;
};

}  // namespace

std::unique_ptr<FrameStore> open_frame_store(const std::string& path) {
  if (fs::is_directory(path)) return std::make_unique<KittiStore>(path);
  return std::make_unique<SequencesStore>(path);
}

}  // namespace dcuprl
