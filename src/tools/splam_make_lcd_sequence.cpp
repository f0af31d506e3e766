// splam_make_lcd_sequence: builds a loop closure sequence with ground truth from the real frames of
// SPLAM_DATA_DIR/rgbd_frames (read in place), for splam_lcd. Seeded, so the output is reproducible.
//
//   splam_make_lcd_sequence OUT_DIR [--seed N] [--grid G] [--frames F]
//
// Places: a GxG grid of non-overlapping tiles of rtabmap_gtest_rgbd/rgb/17.jpg and of
// tum_fr1xyz/rgb/1305031102.211214.png (2 G^2 places). Each visit of a place is F consecutive
// frames whose window drifts a little, as a slowly moving camera. Passes, in this order:
//   1. first visit of every place (PNG);
//   2. the frames of pass 1 mirrored left-right: new places with the same statistics (hard
//      negatives, never loops);
//   3. every place revisited: window shifted and scaled around the tile, exposure changed per visit
//      (JPEG, various output sizes); ground truth = the frames of its first visit;
//   4. every place revisited again with stronger changes (gain, gamma, blur, noise, every third
//      place grey, BMP or JPEG); ground truth = the frames of its passes 1 and 3;
//   and a last, corrupt file (skipped by splam_lcd, still counted in the ground truth's indices).
// Writes OUT_DIR/images/ and OUT_DIR/gt.png (pixel (i, j) = 255 when image i closes a loop with
// earlier image j, 1-based). Use an STM of at least 2 nodes so that frames of one visit are not
// candidates of each other.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <boost/filesystem.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli_usage.h"

namespace {

struct Place {
  int frame = 0;
  cv::Rect tile;
};

cv::Mat expose(const cv::Mat& in, double gain, double gamma, double bias) {
  cv::Mat f;
  in.convertTo(f, CV_32F, 1.0 / 255.0);
  cv::pow(f, gamma, f);
  cv::Mat out;
  f.convertTo(out, CV_8U, 255.0 * gain, bias);
  return out;
}

struct Visit {
  double shift_x = 0, shift_y = 0, scale = 1, out_scale = 1, gain = 1, gamma = 1, bias = 0;
  bool strong = false;
};

Visit drawVisit(int pass, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Visit v;
  if (pass == 1) return v;
  v.strong = pass == 4;
  const double shift = v.strong ? 0.2 : 0.12, scale = v.strong ? 0.2 : 0.12;
  v.shift_x = shift * u(*rng);
  v.shift_y = shift * u(*rng);
  v.scale = 1.0 + scale * u(*rng);
  v.out_scale = 0.8 + 0.25 * (u(*rng) + 1.0);  // output 0.8..1.3 x
  v.gain = v.strong ? (u(*rng) > 0 ? 1.5 : 0.55) : 1.0 + 0.25 * u(*rng);
  v.gamma = v.strong ? (u(*rng) > 0 ? 1.4 : 0.7) : 1.0 + 0.15 * u(*rng);
  v.bias = v.strong ? 10.0 * u(*rng) : 0.0;
  return v;
}

/** Frame k of a visit: the window drifts by 4% of the tile per frame; small exposure jitter. */
cv::Mat visitFrame(const cv::Mat& frame, const cv::Rect& tile, const Visit& v, int k, int frames,
                   std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double drift = 0.04 * (k - (frames - 1) / 2.0);
  const int w = std::min(frame.cols, static_cast<int>(tile.width * v.scale));
  const int h = std::min(frame.rows, static_cast<int>(tile.height * v.scale));
  int x = tile.x + static_cast<int>((v.shift_x + drift) * tile.width) - (w - tile.width) / 2;
  int y = tile.y + static_cast<int>(v.shift_y * tile.height) - (h - tile.height) / 2;
  x = std::max(0, std::min(frame.cols - w, x));
  y = std::max(0, std::min(frame.rows - h, y));
  cv::Mat crop = frame(cv::Rect(x, y, w, h)).clone();
  if (v.out_scale != 1.0)
    cv::resize(crop, crop, cv::Size(), v.out_scale, v.out_scale, cv::INTER_AREA);
  cv::Mat out = expose(crop, v.gain * (1.0 + 0.05 * u(*rng)), v.gamma, v.bias);
  if (v.strong) {
    cv::GaussianBlur(out, out, cv::Size(0, 0), 1.0);
    cv::Mat noise(out.size(), CV_16SC(out.channels()));
    cv::theRNG().state = (*rng)();
    cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(5));
    out.convertTo(out, CV_16S);
    out += noise;
    out.convertTo(out, CV_8U);
  }
  return out;
}

using SaveFn = std::function<int(const cv::Mat&, const std::string&, int, const std::string&)>;

/** The four passes over the places (see the top of the file); fills the ground truth. */
void writePasses(const std::vector<cv::Mat>& frames, const std::vector<Place>& places, int n_frames,
                 unsigned seed, const SaveFn& save, cv::Mat* gt) {
  const int n_places = static_cast<int>(places.size());
  std::mt19937 rng(seed);
  // visits[pass][place] = image indices of that visit
  std::vector<std::vector<std::vector<int>>> visits(5, std::vector<std::vector<int>>(n_places));
  std::vector<std::vector<cv::Mat>> first(n_places);
  const char* names[] = {"", "place", "mirror", "revisit", "strong"};
  for (int pass = 1; pass <= 4; ++pass) {
    const std::vector<int> earlier = pass == 3   ? std::vector<int>{1}
                                     : pass == 4 ? std::vector<int>{1, 3}
                                                 : std::vector<int>{};
    for (int p = 0; p < n_places; ++p) {
      const Visit v = drawVisit(pass, &rng);
      for (int k = 0; k < n_frames; ++k) {
        cv::Mat m;
        if (pass == 2) {
          cv::flip(first[p][k], m, 1);
        } else {
          m = visitFrame(frames[places[p].frame], places[p].tile, v, k, n_frames, &rng);
          if (pass == 1) first[p].push_back(m);
          if (pass == 4 && p % 3 == 0) cv::cvtColor(m, m, cv::COLOR_BGR2GRAY);
        }
        const char* ext = pass <= 2 ? "png" : pass == 3 || p % 2 == 0 ? "jpg" : "bmp";
        const int i = save(m, names[pass] + std::to_string(p), k, ext);
        visits[pass][p].push_back(i);
        for (int e : earlier) {
          for (int j : visits[e][p]) gt->at<uint8_t>(i - 1, j - 1) = 255;
        }
      }
    }
  }
}

const char kUsage[] =
    "usage: splam_make_lcd_sequence OUT_DIR [--seed N] [--grid G] [--frames F]\n"
    "  writes a seeded loop closure sequence (OUT_DIR/images/, OUT_DIR/gt.png) for splam_lcd from the\n"
    "  frames of " SPLAM_DATA_DIR "/rgbd_frames (defaults: seed 1, grid 3, frames 3)\n";

/** OUT_DIR and the options; 0, or 2 after printing the reason and the usage on stderr. */
int parseArgs(int argc, char** argv, std::string* out, unsigned* seed, int* grid, int* n_frames) {
  using splam_mm::tools::usageError;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.empty() || a[0] != '-') {
      if (!out->empty()) return usageError("splam_make_lcd_sequence", "more than one OUT_DIR: " + a, kUsage);
      *out = a;
      continue;
    }
    if (a != "--seed" && a != "--grid" && a != "--frames") {
      return usageError("splam_make_lcd_sequence", "unknown option " + a, kUsage);
    }
    if (i + 1 >= argc) return usageError("splam_make_lcd_sequence", a + " needs a value", kUsage);
    try {
      const std::string v = argv[++i];
      if (a == "--seed") *seed = static_cast<unsigned>(std::stoul(v));
      if (a == "--grid") *grid = std::max(1, std::stoi(v));
      if (a == "--frames") *n_frames = std::max(1, std::stoi(v));
    } catch (const std::exception&) {
      return usageError("splam_make_lcd_sequence", a + " needs a number", kUsage);
    }
  }
  if (out->empty()) return usageError("splam_make_lcd_sequence", "missing OUT_DIR", kUsage);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (splam_mm::tools::helpRequested(argc, argv)) return splam_mm::tools::printHelp(kUsage);
  std::string out;
  unsigned seed = 1;
  int grid = 3, n_frames = 3;
  if (const int rc = parseArgs(argc, argv, &out, &seed, &grid, &n_frames)) return rc;
  const std::string data = std::string(SPLAM_DATA_DIR) + "/rgbd_frames/";
  const std::vector<cv::Mat> frames{cv::imread(data + "rtabmap_gtest_rgbd/rgb/17.jpg"),
                                    cv::imread(data + "tum_fr1xyz/rgb/1305031102.211214.png")};
  for (const auto& f : frames) {
    if (f.empty()) {
      std::fprintf(stderr, "cannot read the frames in %s\n", data.c_str());
      return 1;
    }
  }
  std::vector<Place> places;
  for (int f = 0; f < 2; ++f) {
    const int w = frames[f].cols / grid, h = frames[f].rows / grid;
    for (int r = 0; r < grid; ++r)
      for (int c = 0; c < grid; ++c) places.push_back({f, cv::Rect(c * w, r * h, w, h)});
  }
  const int n_places = static_cast<int>(places.size());
  const int total = 4 * n_places * n_frames + 1;
  boost::filesystem::create_directories(out + "/images");
  cv::Mat gt = cv::Mat::zeros(total, total, CV_8U);
  int index = 0;
  auto save = [&](const cv::Mat& im, const std::string& what, int k, const std::string& ext) {
    char name[512];
    std::snprintf(name, sizeof name, "%s/images/%04d_%s_%d.%s", out.c_str(), ++index, what.c_str(),
                  k, ext.c_str());
    cv::imwrite(name, im, {cv::IMWRITE_JPEG_QUALITY, 90});
    return index;
  };
  writePasses(frames, places, n_frames, seed, save, &gt);
  char corrupt[512];
  std::snprintf(corrupt, sizeof corrupt, "%s/images/%04d_corrupt.jpg", out.c_str(), ++index);
  std::ofstream(corrupt) << "\xFF\xD8\xFF not really a JPEG";
  cv::imwrite(out + "/gt.png", gt);
  std::printf("%d images (%d places x %d frames x 4 passes, 1 corrupt) and gt.png in %s\n", index,
              n_places, n_frames, out.c_str());
  return 0;
}
