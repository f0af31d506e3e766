// splam_make_lcd_sequence: builds a loop closure sequence with ground truth from the real frames of
// SPLAM_DATA_DIR/rgbd_frames (read in place), for splam_lcd. Seeded, so the output is reproducible.
//
//   splam_make_lcd_sequence OUT_DIR [--seed N] [--grid G]
//
// Places: a GxG grid of non-overlapping tiles of rtabmap_gtest_rgbd/rgb/17.jpg and of
// tum_fr1xyz/rgb/1305031102.211214.png (2 G^2 places). Passes, in this order:
//   1. every tile as is (PNG);
//   2. every tile mirrored left-right: new places whose statistics match (hard negatives);
//   3. every place revisited: window shifted and scaled around the tile, exposure changed (JPEG,
//      various output sizes);
//   4. every place revisited again with stronger changes (gain, gamma, blur, noise, some grey,
//      BMP), ground truth = its pass 1 and pass 3 images;
//   and a last, corrupt file (skipped by splam_lcd, still counted in the ground truth's indices).
// Writes OUT_DIR/images/ and OUT_DIR/gt.png (pixel (i, j) = 255 when image i closes a loop with
// earlier image j, 1-based).
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <boost/filesystem.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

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

cv::Mat revisit(const cv::Mat& frame, const cv::Rect& tile, bool strong, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double shift = strong ? 0.2 : 0.12, scale = strong ? 0.2 : 0.12;
  const double s = 1.0 + scale * u(*rng);
  const int w = static_cast<int>(tile.width * s), h = static_cast<int>(tile.height * s);
  int x = tile.x + static_cast<int>(shift * tile.width * u(*rng)) - (w - tile.width) / 2;
  int y = tile.y + static_cast<int>(shift * tile.height * u(*rng)) - (h - tile.height) / 2;
  x = std::max(0, std::min(frame.cols - w, x));
  y = std::max(0, std::min(frame.rows - h, y));
  cv::Mat crop = frame(cv::Rect(x, y, std::min(w, frame.cols), std::min(h, frame.rows))).clone();
  const double out_scale = 0.8 + 0.5 * (u(*rng) + 1.0) / 2.0;  // output 0.8..1.3 x
  cv::resize(crop, crop, cv::Size(), out_scale, out_scale, cv::INTER_AREA);
  const double gain = strong ? (u(*rng) > 0 ? 1.5 : 0.55) : 1.0 + 0.25 * u(*rng);
  const double gamma = strong ? (u(*rng) > 0 ? 1.4 : 0.7) : 1.0 + 0.15 * u(*rng);
  cv::Mat out = expose(crop, gain, gamma, strong ? 10.0 * u(*rng) : 0.0);
  if (strong) {
    cv::GaussianBlur(out, out, cv::Size(0, 0), 1.0);
    cv::Mat noise(out.size(), out.type());
    cv::theRNG().state = (*rng)();
    cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(5));
    cv::add(out, noise, out, cv::noArray(), out.type());
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: splam_make_lcd_sequence OUT_DIR [--seed N] [--grid G]\n");
    return 2;
  }
  const std::string out = argv[1];
  unsigned seed = 1;
  int grid = 3;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (std::string(argv[i]) == "--seed") seed = static_cast<unsigned>(std::stoul(argv[i + 1]));
    if (std::string(argv[i]) == "--grid") grid = std::max(1, std::stoi(argv[i + 1]));
  }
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
  const int total = 4 * n_places + 1;
  boost::filesystem::create_directories(out + "/images");
  cv::Mat gt = cv::Mat::zeros(total, total, CV_8U);
  std::mt19937 rng(seed);
  int index = 0;
  auto save = [&](const cv::Mat& im, const std::string& what, const std::string& ext) {
    ++index;
    char name[256];
    std::snprintf(name, sizeof name, "%s/images/%04d_%s.%s", out.c_str(), index, what.c_str(),
                  ext.c_str());
    cv::imwrite(name, im, {cv::IMWRITE_JPEG_QUALITY, 90});
    return index;
  };
  std::vector<int> first(n_places), third(n_places);
  for (int p = 0; p < n_places; ++p) {
    first[p] = save(frames[places[p].frame](places[p].tile), "place" + std::to_string(p), "png");
  }
  for (int p = 0; p < n_places; ++p) {
    cv::Mat m;
    cv::flip(frames[places[p].frame](places[p].tile), m, 1);
    save(m, "mirror" + std::to_string(p), "png");
  }
  for (int p = 0; p < n_places; ++p) {
    third[p] = save(revisit(frames[places[p].frame], places[p].tile, false, &rng),
                    "revisit" + std::to_string(p), "jpg");
    gt.at<uint8_t>(third[p] - 1, first[p] - 1) = 255;
  }
  for (int p = 0; p < n_places; ++p) {
    cv::Mat m = revisit(frames[places[p].frame], places[p].tile, true, &rng);
    if (p % 3 == 0) cv::cvtColor(m, m, cv::COLOR_BGR2GRAY);
    const int i = save(m, "strong" + std::to_string(p), p % 2 ? "bmp" : "jpg");
    gt.at<uint8_t>(i - 1, first[p] - 1) = 255;
    gt.at<uint8_t>(i - 1, third[p] - 1) = 255;
  }
  ++index;
  char corrupt[256];
  std::snprintf(corrupt, sizeof corrupt, "%s/images/%04d_corrupt.jpg", out.c_str(), index);
  std::ofstream(corrupt) << "\xFF\xD8\xFF not really a JPEG";
  cv::imwrite(out + "/gt.png", gt);
  std::printf("%d images (%d places, 1 corrupt) and gt.png in %s\n", index, n_places, out.c_str());
  return 0;
}
