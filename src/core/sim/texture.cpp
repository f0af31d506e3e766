// Procedural and photo textures. Drawing uses OpenCV on a cv::Mat that is then copied into the
// OpenCV-free Texture; random choices come from std::mt19937 seeded by the spec (deterministic).
#include "splam_mm/core/sim/texture.h"

#include <algorithm>
#include <random>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace splam_mm {
namespace core {
namespace sim {
namespace {

constexpr int kMaxSide = 1024;  // px, largest generated texture side

cv::Scalar bgr(const std::array<int, 3>& c, double gain = 1.0) {
  auto f = [gain](int v) { return std::min(255.0, std::max(0.0, v * gain)); };
  return cv::Scalar(f(c[2]), f(c[1]), f(c[0]));
}

cv::Size sideSizes(const TextureSpec& s) {
  const int w = std::max(4, std::min(kMaxSide, static_cast<int>(std::lround(s.width * s.pixels_per_metre))));
  const int h = std::max(4, std::min(kMaxSide, static_cast<int>(std::lround(s.height * s.pixels_per_metre))));
  return cv::Size(w, h);
}

void addNoise(cv::Mat* img, double amplitude, std::mt19937* rng) {
  if (amplitude <= 0.0) return;
  std::normal_distribution<float> n(0.f, static_cast<float>(amplitude));
  for (int r = 0; r < img->rows; ++r) {
    cv::Vec3b* row = img->ptr<cv::Vec3b>(r);
    for (int c = 0; c < img->cols; ++c) {
      const float d = n(*rng);
      for (int k = 0; k < 3; ++k) row[c][k] = cv::saturate_cast<uint8_t>(row[c][k] + d);
    }
  }
}

void drawBricks(const TextureSpec& s, cv::Mat* img, std::mt19937* rng) {
  const int rows = 8, cols = 4;
  const int bh = img->rows / rows, bw = img->cols / cols;
  std::uniform_real_distribution<double> g(0.8, 1.15);
  img->setTo(bgr(s.color2));
  for (int r = 0; r < rows; ++r) {
    const int off = (r % 2) * bw / 2;
    for (int c = -1; c <= cols; ++c) {
      const cv::Rect brick(c * bw + off + 2, r * bh + 2, bw - 4, bh - 4);
      cv::rectangle(*img, brick, bgr(s.color, g(*rng)), cv::FILLED);
    }
  }
}

void drawTiles(const TextureSpec& s, cv::Mat* img, std::mt19937* rng) {
  std::uniform_real_distribution<double> g(0.93, 1.07);
  const int n = 2;
  const int tw = img->cols / n, th = img->rows / n;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c)
      cv::rectangle(*img, cv::Rect(c * tw, r * th, tw, th), bgr(s.color, g(*rng)), cv::FILLED);
  for (int k = 0; k <= n; ++k) {
    cv::line(*img, cv::Point(k * tw, 0), cv::Point(k * tw, img->rows), bgr(s.color2), 2);
    cv::line(*img, cv::Point(0, k * th), cv::Point(img->cols, k * th), bgr(s.color2), 2);
  }
}

void drawWood(const TextureSpec& s, cv::Mat* img, std::mt19937* rng) {
  std::uniform_real_distribution<double> phase(0.0, 6.28);
  const double p1 = phase(*rng), p2 = phase(*rng);
  for (int c = 0; c < img->cols; ++c) {
    const double x = static_cast<double>(c) / img->cols;
    const double k = 0.85 + 0.1 * std::sin(40.0 * x + p1) + 0.05 * std::sin(170.0 * x + p2);
    cv::line(*img, cv::Point(c, 0), cv::Point(c, img->rows), bgr(s.color, k));
  }
}

void drawChecker(const TextureSpec& s, cv::Mat* img) {
  const int n = 8;
  const int cw = img->cols / n, ch = img->rows / n;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c)
      cv::rectangle(*img, cv::Rect(c * cw, r * ch, cw, ch), (r + c) % 2 ? bgr(s.color) : bgr(s.color2),
                    cv::FILLED);
}

/** A poster / notice board: shapes, lines and text in seeded random colours (feature-rich). */
void drawPoster(const TextureSpec& s, cv::Mat* img, std::mt19937* rng) {
  std::uniform_int_distribution<int> col(0, 255), kind(0, 3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto rnd = [&]() { return cv::Scalar(col(*rng), col(*rng), col(*rng)); };
  const int W = img->cols, H = img->rows;
  img->setTo(rnd());
  const int shapes = 40 + s.seed % 30;
  for (int i = 0; i < shapes; ++i) {
    const cv::Point p(static_cast<int>(u(*rng) * W), static_cast<int>(u(*rng) * H));
    const int size = static_cast<int>((0.03 + 0.15 * u(*rng)) * std::min(W, H));
    switch (kind(*rng)) {
      case 0: cv::circle(*img, p, size / 2, rnd(), cv::FILLED, cv::LINE_AA); break;
      case 1: cv::rectangle(*img, cv::Rect(p.x, p.y, size, size * 2 / 3), rnd(), cv::FILLED); break;
      case 2: {
        std::vector<cv::Point> tri = {p, p + cv::Point(size, size / 3), p + cv::Point(size / 4, size)};
        cv::fillConvexPoly(*img, tri, rnd(), cv::LINE_AA);
        break;
      }
      default: {
        std::string text;
        for (int k = 0; k < 4; ++k) text += static_cast<char>('A' + col(*rng) % 26);
        cv::putText(*img, text, p, cv::FONT_HERSHEY_SIMPLEX, size / 40.0 + 0.4, rnd(), 2, cv::LINE_AA);
      }
    }
  }
  cv::rectangle(*img, cv::Rect(0, 0, W, H), cv::Scalar(20, 20, 20), std::max(2, W / 80));
}

Texture fromMat(const std::string& name, const cv::Mat& bgr_img, double width_m, double height_m) {
  Texture t;
  t.name = name;
  t.width = bgr_img.cols;
  t.height = bgr_img.rows;
  t.width_m = width_m;
  t.height_m = height_m;
  cv::Mat rgb;
  cv::cvtColor(bgr_img, rgb, cv::COLOR_BGR2RGB);
  t.rgb.assign(rgb.data, rgb.data + rgb.total() * 3);
  return t;
}

}  // namespace

Texture makeProceduralTexture(const TextureSpec& s) {
  std::mt19937 rng(static_cast<uint32_t>(s.seed) * 2654435761u + 17u);
  cv::Size size = sideSizes(s);
  if (s.kind == TextureKind::kPlain) size = cv::Size(4, 4);
  cv::Mat img(size, CV_8UC3, bgr(s.color));
  switch (s.kind) {
    case TextureKind::kNoise:
      addNoise(&img, s.amplitude, &rng);
      cv::GaussianBlur(img, img, cv::Size(3, 3), 0.0);
      break;
    case TextureKind::kBricks: drawBricks(s, &img, &rng); addNoise(&img, s.amplitude * 0.5, &rng); break;
    case TextureKind::kTiles: drawTiles(s, &img, &rng); addNoise(&img, s.amplitude * 0.3, &rng); break;
    case TextureKind::kWood: drawWood(s, &img, &rng); break;
    case TextureKind::kChecker: drawChecker(s, &img); break;
    case TextureKind::kPoster: drawPoster(s, &img, &rng); break;
    case TextureKind::kPlain:
    case TextureKind::kPhoto: break;
  }
  return fromMat(s.name, img, s.width, s.height);
}

bool loadPhotoTexture(const TextureSpec& s, Texture* texture, std::string* error) {
  cv::Mat img = cv::imread(s.file, cv::IMREAD_COLOR);
  if (img.empty()) {
    *error = "texture '" + s.name + "': cannot read photo '" + s.file + "'";
    return false;
  }
  const cv::Size size = sideSizes(s);
  cv::Mat resized;
  cv::resize(img, resized, size, 0, 0, cv::INTER_AREA);
  *texture = fromMat(s.name, resized, s.width, s.height);
  return true;
}

Texture makePersonTexture(const Person& p) {
  const double circumference = 2.0 * M_PI * p.radius;
  const int ppm = 100;
  cv::Mat img(static_cast<int>(p.height * ppm), static_cast<int>(circumference * ppm), CV_8UC3);
  const int H = img.rows;
  const auto band = [&](double from_m, double to_m, const cv::Scalar& c) {
    cv::rectangle(img, cv::Rect(0, H - static_cast<int>(to_m * ppm), img.cols,
                                static_cast<int>((to_m - from_m) * ppm) + 1),
                  c, cv::FILLED);
  };
  band(0.0, 0.45 * p.height, cv::Scalar(60, 40, 30));               // trousers
  band(0.45 * p.height, 0.85 * p.height, bgr(p.shirt));             // shirt
  band(0.85 * p.height, p.height, cv::Scalar(120, 150, 200));       // face
  band(0.96 * p.height, p.height, cv::Scalar(30, 30, 40));          // hair
  Texture t = fromMat(p.name, img, circumference, p.height);
  return t;
}

Status TextureLibrary::build(const World& world, std::vector<std::string>* warnings) {
  textures_.clear();
  ids_.clear();
  for (const auto& kv : world.textures) {
    const TextureSpec& spec = kv.second;
    Texture t;
    if (spec.kind == TextureKind::kPhoto) {
      std::string error;
      if (!loadPhotoTexture(spec, &t, &error)) {
        auto fb = world.textures.find(spec.fallback);
        if (spec.fallback.empty() || fb == world.textures.end())
          return Status(StatusCode::kNotFound, world.source + ": " + error + " and it has no fallback");
        if (warnings) warnings->push_back(error + "; using the fallback '" + spec.fallback + "'");
        TextureSpec sized = fb->second;
        sized.width = spec.width;
        sized.height = spec.height;
        t = makeProceduralTexture(sized);
      }
    } else {
      t = makeProceduralTexture(spec);
    }
    t.name = kv.first;
    add(std::move(t));
  }
  return Status::Ok();
}

int TextureLibrary::id(const std::string& name) const {
  auto it = ids_.find(name);
  return it == ids_.end() ? -1 : it->second;
}

int TextureLibrary::add(Texture texture) {
  const int id = static_cast<int>(textures_.size());
  ids_[texture.name] = id;
  textures_.push_back(std::move(texture));
  return id;
}

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
