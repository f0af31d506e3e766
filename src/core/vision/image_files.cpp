#include "splam_mm/core/vision/image_files.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <set>

#include <boost/filesystem.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace fs = boost::filesystem;

namespace splam_mm {
namespace core {

bool hasImageExtension(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  static const std::set<std::string> exts{".jpg", ".jpeg", ".png", ".bmp",  ".pgm",
                                          ".ppm", ".pnm",  ".tif", ".tiff", ".webp"};
  return exts.count(e) > 0;
}

namespace {

bool isDigit(char c) { return c >= '0' && c <= '9'; }

// Compares the digit runs starting at a[i] and b[j] as numbers (any length: leading zeros skipped,
// then the longer run is larger, then digit by digit); advances i and j past the runs.
int compareNumbers(const std::string& a, size_t* i, const std::string& b, size_t* j) {
  size_t ai = *i, bj = *j;
  while (ai < a.size() && a[ai] == '0') ++ai;
  while (bj < b.size() && b[bj] == '0') ++bj;
  size_t ae = ai, be = bj;
  while (ae < a.size() && isDigit(a[ae])) ++ae;
  while (be < b.size() && isDigit(b[be])) ++be;
  *i = ae;
  *j = be;
  if (ae - ai != be - bj) return ae - ai < be - bj ? -1 : 1;
  const int c = a.compare(ai, ae - ai, b, bj, be - bj);
  return c < 0 ? -1 : c > 0 ? 1 : 0;
}

}  // namespace

bool naturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (isDigit(a[i]) && isDigit(b[j])) {
      const int c = compareNumbers(a, &i, b, &j);
      if (c != 0) return c < 0;
    } else if (a[i] != b[j]) {
      return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
    } else {
      ++i, ++j;
    }
  }
  if ((i < a.size()) != (j < b.size())) return j < b.size();  // the shorter rest first
  return a < b;  // equal as numbers ("01" and "1"): the plain string decides
}

Status listImageFiles(const std::string& dir, std::vector<std::string>* paths) {
  paths->clear();
  boost::system::error_code ec;
  if (!fs::is_directory(dir, ec)) return Status(StatusCode::kNotFound, dir + " is not a directory");
  std::vector<fs::path> found;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (fs::is_regular_file(it->path(), ec) && hasImageExtension(it->path().string())) {
      found.push_back(it->path());
    }
  }
  if (ec) return Status(StatusCode::kIoError, "cannot list " + dir + ": " + ec.message());
  std::sort(found.begin(), found.end(),
            [](const fs::path& a, const fs::path& b) {
              return naturalLess(a.filename().string(), b.filename().string());
            });
  for (const auto& p : found) paths->push_back(p.string());
  return Status::Ok();
}

std::string fileStem(const std::string& path) { return fs::path(path).stem().string(); }
std::string fileName(const std::string& path) { return fs::path(path).filename().string(); }

Status parseIntrinsics(const std::string& spec, CameraModel* camera) {
  double v[4];
  char tail = 0;
  if (std::sscanf(spec.c_str(), "%lf,%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &v[3], &tail) == 4) {
    camera->fx = v[0], camera->fy = v[1], camera->cx = v[2], camera->cy = v[3];
  } else {
    std::vector<double> k;
    try {
      cv::FileStorage f(spec, cv::FileStorage::READ);
      if (!f.isOpened()) return Status(StatusCode::kNotFound, "cannot read intrinsics " + spec);
      const cv::FileNode n = f["camera_matrix"];
      if (n.isMap() && !n["data"].empty()) n["data"] >> k;
      if (k.size() != 9 && !n.empty()) {
        cv::Mat m;
        n >> m;
        if (m.total() == 9) m.reshape(1, 1).convertTo(k, CV_64F);
      }
    } catch (const cv::Exception& e) {
      return Status(StatusCode::kCorrupt, "cannot parse intrinsics " + spec + ": " + e.what());
    }
    if (k.size() != 9) return Status(StatusCode::kCorrupt, "no 3x3 camera_matrix in " + spec);
    camera->fx = k[0], camera->fy = k[4], camera->cx = k[2], camera->cy = k[5];
  }
  if (!(camera->fx > 0.0 && camera->fy > 0.0)) {
    return Status(StatusCode::kInvalidArgument, "intrinsics " + spec + ": fx and fy must be > 0");
  }
  return Status::Ok();
}

void limitImageSize(ImageU8* image, int max_side) {
  const int longest = std::max(image->width, image->height);
  if (max_side <= 0 || longest <= max_side || !image->isConsistent()) return;
  const double s = static_cast<double>(max_side) / longest;
  cv::Mat src(image->height, image->width, CV_8UC(image->channels), image->data.data()), dst;
  cv::resize(src, dst, cv::Size(), s, s, cv::INTER_AREA);
  image->width = dst.cols;
  image->height = dst.rows;
  image->data.assign(dst.data, dst.data + dst.total() * dst.elemSize());
}

}  // namespace core
}  // namespace splam_mm
