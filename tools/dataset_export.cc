// dataset_export: a sequences file as image folders. `png`: rgb/%06d.png and depth/%06d.png (16-bit,
// millimetres, 0 = invalid) per sequence; `kitti`: SC-SfMLearner's prepared layout, one folder per
// sequence with %010d.jpg frames and cam.txt, plus train.txt / val.txt.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/kitti_intrinsics.h"
#include "core/cli.h"
#include "core/error.h"
#include "core/rng.h"
#include "core/sequences_io.h"

namespace fs = std::filesystem;
using namespace dcuprl;

namespace {

void write_image(const fs::path& path, const cv::Mat& image, const std::vector<int>& params = {}) {
  if (!cv::imwrite(path.string(), image, params)) throw RunError(path.string() + ": cannot write image");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Export a sequences file as PNG frames and 16-bit depth PNGs, or as the KITTI layout of SC-SfMLearner.",
               "dataset_export");
  std::string path, out, format = "png", sheet;
  int sheet_every = 10;
  int max_sequences = 0, jpeg_quality = 95;
  double val_fraction = 0.1;
  uint64_t seed = 0;
  app.add_option("file", path, "sequences file")->required();
  app.add_option("--out", out, "output folder")->required();
  app.add_option("--format", format, "png | kitti")->check(CLI::IsMember({"png", "kitti"}))->capture_default_str();
  app.add_option("--max-sequences", max_sequences, "export at most this many (0: all)")->check(CLI::NonNegativeNumber);
  app.add_option("--val-fraction", val_fraction, "kitti: share of sequences listed in val.txt")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app.add_option("--seed", seed, "kitti: seed of the train/val split")->capture_default_str();
  app.add_option("--jpeg-quality", jpeg_quality, "kitti: JPEG quality")->capture_default_str()->check(CLI::Range(1, 100));
  app.add_option("--contact-sheet", sheet, "also write a PNG of RGB | depth rows for the first sequence");
  app.add_option("--sheet-every", sheet_every, "contact sheet: one row every N frames")->capture_default_str()->check(CLI::PositiveNumber);
  return run_cli(app, argc, argv, [&] {
    SequencesReader reader(path);
    std::vector<std::string> names = reader.names();
    if (max_sequences > 0 && names.size() > static_cast<size_t>(max_sequences)) names.resize(static_cast<size_t>(max_sequences));
    // The export appears whole or not at all: written as <out>.partial/, renamed when complete.
    if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out))) {
      throw InputError(out + ": already exists and is not an empty folder; remove it or choose another --out");
    }
    if (fs::exists(out)) fs::remove(out);
    recover_directory(out);  // a killed export's .partial goes
    std::vector<std::string> train, val;
    Rng split(derive_seed(seed, "dataset_export.split"));
    size_t frames = 0;
    write_directory(out, [&](const std::string& partial) {
      for (const std::string& name : names) {
        const Sequence s = reader.read(name);
        const int H = static_cast<int>(s.height), W = static_cast<int>(s.width);
        const fs::path dir = fs::path(partial) / name;
        const size_t pixels = static_cast<size_t>(H) * W;
        if (format == "png") {
          fs::create_directories(dir / "rgb");
          fs::create_directories(dir / "depth");
        } else {
          fs::create_directories(dir);
          std::string cam;
          char line[128];
          const std::array<double, 9> K = kitti_from_our_intrinsics(s.camera_K);
          for (int r = 0; r < 3; ++r) {
            std::snprintf(line, sizeof(line), "%.6f %.6f %.6f\n", K[3 * r], K[3 * r + 1], K[3 * r + 2]);
            cam += line;
          }
          write_file_atomically((dir / "cam.txt").string(), cam);
          (split.uniform() < val_fraction ? val : train).push_back(name);
        }
        for (size_t t = 0; t < s.frames(); ++t) {
          cv::Mat rgb(H, W, CV_8UC3, const_cast<uint8_t*>(s.rgb.data() + t * pixels * 3)), bgr;
          cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
          char file[32];
          if (format == "kitti") {
            std::snprintf(file, sizeof(file), "%010zu.jpg", t);
            write_image(dir / file, bgr, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality});
            continue;
          }
          std::snprintf(file, sizeof(file), "%06zu.png", t);
          write_image(dir / "rgb" / file, bgr);
          cv::Mat depth_mm(H, W, CV_16U);
          for (int i = 0; i < H; ++i) {
            for (int j = 0; j < W; ++j) {
              const float d = s.depth[t * pixels + static_cast<size_t>(i) * W + j];
              const bool valid = std::isfinite(d) && d > 0 && d < reader.header().far_m && d * 1000.0f < 65535.0f;
              depth_mm.at<uint16_t>(i, j) = valid ? static_cast<uint16_t>(std::lround(d * 1000.0f)) : 0;
            }
          }
          write_image(dir / "depth" / file, depth_mm);
        }
        frames += s.frames();
        if (!sheet.empty() && name == names.front()) {
          std::vector<cv::Mat> rows;
          for (size_t t = 0; t < s.frames(); t += static_cast<size_t>(std::max(1, sheet_every))) {
            cv::Mat rgb(H, W, CV_8UC3, const_cast<uint8_t*>(s.rgb.data() + t * pixels * 3)), bgr, row;
            cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
            cv::Mat depth(H, W, CV_32F, const_cast<float*>(s.depth.data() + t * pixels)), depth8, colored;
            depth.convertTo(depth8, CV_8U, -255.0 / 10.0, 255.0);  // near bright, 10 m and sky dark
            cv::applyColorMap(depth8, colored, cv::COLORMAP_INFERNO);
            cv::hconcat(bgr, colored, row);
            rows.push_back(row);
          }
          cv::Mat all;
          cv::vconcat(rows, all);
          write_image(sheet, all);
        }
      }
      if (format == "kitti") {
        if (val.empty() && train.size() > 1) {  // keep at least one validation sequence
          val.push_back(train.back());
          train.pop_back();
        }
        auto list = [](const std::vector<std::string>& v) {
          std::string text;
          for (const auto& n : v) text += n + "\n";
          return text;
        };
        write_file_atomically((fs::path(partial) / "train.txt").string(), list(train));
        write_file_atomically((fs::path(partial) / "val.txt").string(), list(val));
      }
    });
    std::printf("%s: %zu sequences, %zu frames exported as %s\n", out.c_str(), names.size(), frames, format.c_str());
  });
}
