// RGB-D rendering of the 2.5D scene by ray casting. Pixel (u, v), xn = (u - cx) / fx and
// yn = (v - cy) / fy, looks along a 3D ray whose horizontal part is forward + (xn / den) * right and
// which descends `slope` per metre of horizontal travel (den, slope: see the constructor; a level
// camera has den = 1, slope = yn, so a column is one vertical plane and one 2D cast). A pitched
// camera casts one 2D ray per pixel against the primitives of its column's wedge of directions.
// A surface at horizontal travel t is at optical depth t / den and height z_cam - slope * t. Every
// pixel's world point is computed exactly, so textures are perspective-correct.
#include <algorithm>
#include <cmath>
#include <string>
#include <system_error>
#include <thread>

#include "splam_mm/core/sim/sensors.h"

#include "camera_columns.h"

namespace splam_mm {
namespace core {
namespace sim {
namespace {

constexpr int kGaussTable = 1 << 16;
constexpr int kColumnBlock = 4;  // columns a rendering thread takes at a time (small: a descheduled
                                  // worker holds back the frame by one block at most)

/** Column u's noise stream in a frame: a splitmix32 hash of the frame's draw and u (never 0, which
 *  xorshift would keep). */
uint32_t columnState(uint32_t frame_state, int u) {
  uint32_t z = frame_state + 0x9E3779B9u * static_cast<uint32_t>(u + 1);
  z = (z ^ (z >> 16)) * 0x85EBCA6Bu;
  z = (z ^ (z >> 13)) * 0xC2B2AE35u;
  z ^= z >> 16;
  return z | 1u;
}

Status bad(const std::string& field, const std::string& what) {
  return Status(StatusCode::kInvalidArgument, field + ": " + what);
}

inline uint32_t xorshift(uint32_t* s) {
  uint32_t x = *s;
  x ^= x << 13;
  x ^= x >> 17;
  x ^= x << 5;
  *s = x;
  return x;
}

/** What one pixel sees before lighting. */
struct Surface {
  double z = 0.0;        // depth (m), 0 = nothing
  float rgb[3] = {128.f, 128.f, 128.f};
  float shade = 1.f;
};

void sampleWall(const Scene& scene, const RayHit& h, double v, Surface* s) {
  const auto& posters = scene.posters();
  for (int i = h.poster_begin; i < h.poster_end; ++i) {
    const ScenePoster& p = posters[i];
    if (h.u >= p.u0 && h.u < p.u1 && v >= p.v0 && v < p.v1) {
      scene.textures().get(p.texture).sample((h.u - p.u0) * p.scale_u, (v - p.v0) * p.scale_v, s->rgb);
      return;
    }
  }
  scene.textures().get(h.texture).sample(h.u, v, s->rgb);
}

}  // namespace

Status CameraConfig::validate() const {
  if (width < 8 || height < 8 || width > 4096 || height > 4096) return bad("camera/width,height", "must be in [8, 4096] px");
  if (fx <= 0.0 && !(hfov_deg > 1.0 && hfov_deg < 170.0)) return bad("camera/hfov_deg", "must be in (1, 170) deg");
  if (!std::isfinite(fx) || !std::isfinite(fy) || !std::isfinite(cx) || !std::isfinite(cy)) return bad("camera/fx,fy,cx,cy", "must be finite");
  if (!(z > 0.0 && z < 10.0) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(yaw))
    return bad("camera/x,y,z,yaw", "mount must be finite with 0 < z < 10 m");
  if (!(std::abs(pitch) <= 1.0)) return bad("camera/pitch", "must be in [-1, 1] rad");
  const CameraModel m = model();  // every row's ray must go forward (no pixel looking back)
  for (double yn : {-m.cy / m.fy, (height - 1 - m.cy) / m.fy}) {
    if (std::cos(pitch) - yn * std::sin(pitch) < 0.05)
      return bad("camera/pitch", "too steep for the vertical field of view (rays would point backwards)");
  }
  if (!(rate > 0.0 && rate <= 120.0)) return bad("camera/rate", "must be in (0, 120] Hz");
  if (!(depth_min >= 0.0 && depth_max > depth_min && depth_max <= 65.0))
    return bad("camera/depth_min, depth_max", "need 0 <= depth_min < depth_max <= 65 m (16-bit mm)");
  if (!(depth_noise_a >= 0.0 && depth_noise_b >= 0.0 && depth_noise_a < 1.0 && depth_noise_b < 1.0))
    return bad("camera/depth_noise_a,b", "must be in [0, 1)");
  if (!(rgb_noise >= 0.0 && rgb_noise <= 64.0)) return bad("camera/rgb_noise", "must be in [0, 64]");
  if (render_threads < 1 || render_threads > 16) return bad("camera/render_threads", "must be in [1, 16]");
  if (!(render_distance > depth_max && render_distance <= 1000.0)) return bad("camera/render_distance", "must be in (depth_max, 1000] m");
  return Status::Ok();
}

Rigid3 CameraConfig::opticalInLink() {
  // Optical frame (z forward, x right, y down) in camera_link (x forward, y left, z up).
  Eigen::Matrix3d optical;
  optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return Rigid3(Eigen::Quaterniond(optical), Eigen::Vector3d::Zero());
}

Rigid3 CameraConfig::mount() const {
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY())).toRotationMatrix();
  return Rigid3(Eigen::Quaterniond(r), Eigen::Vector3d(x, y, z));
}

CameraModel CameraConfig::model() const {
  CameraModel m;
  m.width = width;
  m.height = height;
  m.fx = fx > 0.0 ? fx : 0.5 * width / std::tan(0.5 * hfov_deg * M_PI / 180.0);
  m.fy = fy > 0.0 ? fy : m.fx;
  m.cx = cx >= 0.0 ? cx : 0.5 * (width - 1);
  m.cy = cy >= 0.0 ? cy : 0.5 * (height - 1);
  m.local_transform = mount() * opticalInLink();
  return m;
}

CameraRenderer::CameraRenderer(const CameraConfig& config, uint32_t seed)
    : config_(config), model_(config.model()), rng_(seed), gauss_(kGaussTable) {
  std::normal_distribution<float> n(0.f, 1.f);
  for (float& g : gauss_) g = n(rng_);
  // Pixel (xn, yn) looks along forward' + xn right + yn down' with forward' and down' pitched:
  // per metre of optical depth it travels den = cos p - yn sin p horizontally (along
  // forward + (xn / den) right) and descends (sin p + yn cos p), i.e. slope = tan(p + atan yn).
  const double cp = std::cos(config_.pitch), sp = std::sin(config_.pitch);
  rows_.resize(config_.height);
  for (int v = 0; v < config_.height; ++v) {
    const double yn = (v - model_.cy) / model_.fy;
    rows_[v].den = cp - yn * sp;
    rows_[v].slope = (sp + yn * cp) / rows_[v].den;
  }
}

namespace {

/** Where the ray (height zc - slope * t at travel t) sees hit h: its side at z_in, or a solid's
 *  top cap; 0 = not at all. *cap tells which. */
double visibleAt(const RayHit& h, double zc, double slope, bool* cap) {
  const double hz = zc - slope * h.z_in;
  *cap = false;
  if (hz >= h.bottom && hz < h.top) return h.z_in;
  if (h.solid && slope > 1e-9 && hz >= h.top) {
    const double t_top = (zc - h.top) / slope;
    if (t_top <= h.z_out) return *cap = true, t_top;
  }
  return 0.0;
}

/** Fills s from hit h seen at travel t along o + t * dir. */
void sampleHit(const Scene& scene, const RayHit& h, bool cap, double t, const Eigen::Vector2d& o,
               const Eigen::Vector2d& dir, double zc, double slope, Surface* s) {
  s->z = t;
  if (cap) {
    const Eigen::Vector2d p = o + t * dir;
    scene.textures().get(h.texture).sample(p.x(), p.y(), s->rgb);
    return;
  }
  s->shade = h.shade;
  sampleWall(scene, h, zc - slope * t, s);
}

/** The floor or the ceiling at travel t_plane (t_floor: the floor's). */
void samplePlane(const Scene& scene, double t_plane, double t_floor, const Eigen::Vector2d& o,
                 const Eigen::Vector2d& dir, Surface* s) {
  const bool floor = t_plane == t_floor;
  const Eigen::Vector2d p = o + t_plane * dir;
  s->z = t_plane;
  s->shade = floor ? 0.95f : 1.0f;
  scene.textures().get(floor ? scene.floorTexture() : scene.ceilingTexture()).sample(p.x(), p.y(), s->rgb);
}

/** What the ray o + t * dir (t: horizontal travel along dir's forward component), descending by
 *  `slope` per unit t from height zc, sees first within t <= max_t, from hits sorted by z_in. */
bool trace(const Scene& scene, const std::vector<RayHit>& hits, const Eigen::Vector2d& o,
           const Eigen::Vector2d& dir, double zc, double slope, double max_t, Surface* s) {
  const double t_floor = slope > 1e-9 ? zc / slope : 1e30;
  const double t_ceil = slope < -1e-9 ? (zc - scene.ceilingHeight()) / slope : 1e30;
  const double t_plane = std::min(t_floor, t_ceil);
  for (const RayHit& h : hits) {
    if (h.z_in > t_plane) break;
    bool cap = false;
    const double t = visibleAt(h, zc, slope, &cap);
    if (t > 0.0) return sampleHit(scene, h, cap, t, o, dir, zc, slope, s), true;
  }
  if (t_plane > max_t) return false;
  samplePlane(scene, t_plane, t_floor, o, dir, s);
  return true;
}

/** The same from candidates sorted by distance: the nearest visible one, stopping as soon as the
 *  remaining candidates are all farther than what was found. for_each(fn) calls fn(item) for each
 *  candidate in order until fn returns false. */
template <class ForEach>
bool traceNearest(const Scene& scene, const ForEach& for_each, const Eigen::Vector2d& o,
                  const Eigen::Vector2d& dir, double zc, double slope, double max_t, Surface* s) {
  const double t_floor = slope > 1e-9 ? zc / slope : 1e30;
  const double t_ceil = slope < -1e-9 ? (zc - scene.ceilingHeight()) / slope : 1e30;
  const double t_plane = std::min(t_floor, t_ceil);
  double best = std::min(t_plane, max_t);
  const double metres_per_t = dir.norm();
  RayHit h, best_hit;
  bool found = false, best_cap = false;
  for_each([&](const Scene::Candidates::Item& c) {
    if (c.min_distance > best * metres_per_t) return false;
    if (!scene.castRay(o, dir, best, c, &h)) return true;
    bool cap = false;
    const double t = visibleAt(h, zc, slope, &cap);
    if (t > 0.0 && t < best) {
      best = t;
      best_hit = h;
      best_cap = cap;
      found = true;
    }
    return true;
  });
  if (found) return sampleHit(scene, best_hit, best_cap, best, o, dir, zc, slope, s), true;
  if (t_plane > max_t) return false;
  samplePlane(scene, t_plane, t_floor, o, dir, s);
  return true;
}

/** How far (m) any ray between the directions d0 and d1 can see: when both meet the same
 *  floor-to-ceiling segment first, every ray in between meets it too, no farther than the farther
 *  of the two points (a segment lies within the disc through its end points); else max_distance. */
double wedgeReach(const Scene& scene, const Eigen::Vector2d& o, const Eigen::Vector2d& d0,
                  const Eigen::Vector2d& d1, double max_distance) {
  thread_local std::vector<RayHit> hits;
  const void* wall[2] = {nullptr, nullptr};
  double dist[2] = {0.0, 0.0};
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector2d& d = k == 0 ? d0 : d1;
    scene.castRay(o, d, max_distance / d.norm(), &hits);
    for (const RayHit& h : hits) {
      if (!h.solid && h.bottom <= 0.f && h.top >= scene.ceilingHeight()) {
        wall[k] = h.primitive;
        dist[k] = h.z_in * d.norm();
        break;
      }
    }
  }
  if (wall[0] == nullptr || wall[0] != wall[1]) return max_distance;
  return std::max(dist[0], dist[1]) + 1e-6;
}

}  // namespace

CameraRenderer::~CameraRenderer() = default;

void CameraRenderer::render(const Scene& scene, const Pose2D& base_pose, double exposure, RgbdImage* out) {
  renderWith(Mode::kColumnLists, scene, base_pose, exposure, out);
}

void CameraRenderer::renderReference(const Scene& scene, const Pose2D& base_pose, double exposure, RgbdImage* out) {
  renderWith(Mode::kReference, scene, base_pose, exposure, out);
}

struct CameraRenderer::Frame {
  Eigen::Vector2d c, forward, right;
  bool level = false;  // one vertical plane per column: one 2D cast per column
  bool lists = false;  // pitched: per-pixel casts against the column's spans (ColumnLists)
  float gain = 1.f;
};

void CameraRenderer::renderWith(Mode mode, const Scene& scene, const Pose2D& base_pose, double exposure,
                                RgbdImage* out) {
  const int W = config_.width, H = config_.height;
  out->width = W;
  out->height = H;
  out->rgb.resize(3 * static_cast<size_t>(W) * H);
  out->depth_mm.resize(static_cast<size_t>(W) * H);
  const Pose2D cam = sensorPose(base_pose, config_.x, config_.y, config_.yaw);
  Frame f;
  f.c = cam.translation();
  f.forward = Eigen::Vector2d(std::cos(cam.theta), std::sin(cam.theta));
  f.right = Eigen::Vector2d(std::sin(cam.theta), -std::cos(cam.theta));
  f.level = config_.pitch == 0.0 && mode == Mode::kColumnLists;
  f.lists = !f.level && mode == Mode::kColumnLists;
  f.gain = static_cast<float>(exposure);
  if (f.lists) {
    if (!columns_) columns_ = std::make_unique<ColumnLists>();
    ColumnCamera cc;
    cc.centre = Eigen::Vector3d(f.c.x(), f.c.y(), config_.z);
    cc.forward = f.forward;
    cc.right = f.right;
    cc.pitch = config_.pitch;
    cc.fx = model_.fx;
    cc.fy = model_.fy;
    cc.cx = model_.cx;
    cc.cy = model_.cy;
    cc.width = W;
    cc.height = H;
    columns_->build(scene, cc);
  }
  const uint32_t frame_state = static_cast<uint32_t>(rng_());  // one draw per frame: deterministic
  const int threads = std::min(config_.render_threads, (W + kColumnBlock - 1) / kColumnBlock);
  scratch_.resize(static_cast<size_t>(std::max(threads, 1)));
  std::atomic<int> next(0);  // the next block of columns to render, taken by whichever thread is free
  std::vector<std::thread> workers;
  try {
    for (int k = 1; k < threads; ++k) {
      workers.emplace_back([&, k] { renderColumns(scene, f, frame_state, &next, &scratch_[k], out); });
    }
  } catch (const std::system_error&) {  // no thread to be had: this one takes the blocks left
  }
  renderColumns(scene, f, frame_state, &next, &scratch_[0], out);
  for (std::thread& w : workers) w.join();
}

void CameraRenderer::renderColumns(const Scene& scene, const Frame& f, uint32_t frame_state, std::atomic<int>* next,
                                   Scratch* scratch, RgbdImage* out) {
  const int W = config_.width;
  for (int u0 = next->fetch_add(kColumnBlock); u0 < W; u0 = next->fetch_add(kColumnBlock)) {
    for (int u = u0; u < std::min(u0 + kColumnBlock, W); ++u) {
      uint32_t state = columnState(frame_state, u);
      renderColumn(scene, f, u, &state, scratch, out);
    }
  }
}

void CameraRenderer::renderColumn(const Scene& scene, const Frame& f, int u, uint32_t* state, Scratch* scratch,
                                  RgbdImage* out) {
  const double xn = (u - model_.cx) / model_.fx;
  const Eigen::Vector2d d_top = f.forward + (xn / rows_.front().den) * f.right;
  const Eigen::Vector2d d_bottom = f.forward + (xn / rows_.back().den) * f.right;
  if (f.level) {
    scene.castRay(f.c, d_top, config_.render_distance, &scratch->hits);
  } else if (!f.lists) {
    const double den_max = std::max(rows_.front().den, rows_.back().den);
    const double reach = config_.render_distance * den_max * std::max(d_top.norm(), d_bottom.norm());
    scene.candidates(f.c, d_top, d_bottom, std::min(reach, wedgeReach(scene, f.c, d_top, d_bottom, reach)),
                     &scratch->candidates);
  }
  const std::vector<ColumnSpan>* spans = f.lists ? &columns_->column(u) : nullptr;
  const std::vector<Scene::Candidates::Item>* items = f.lists ? &columns_->items().items : nullptr;
  for (int v = 0; v < config_.height; ++v) {
    const Row& row = rows_[v];
    const Eigen::Vector2d dir = f.level ? d_top : Eigen::Vector2d(f.forward + (xn / row.den) * f.right);
    const double max_t = config_.render_distance * row.den;
    Surface s;
    bool seen = false;
    if (f.level) {
      seen = trace(scene, scratch->hits, f.c, dir, config_.z, row.slope, max_t, &s);
    } else if (f.lists) {
      seen = traceNearest(scene, [&](const auto& fn) {
        for (const ColumnSpan& sp : *spans) {
          if (v >= sp.v0 && v <= sp.v1 && !fn((*items)[sp.item])) return;
        }
      }, f.c, dir, config_.z, row.slope, max_t, &s);
    } else {
      seen = traceNearest(scene, [&](const auto& fn) {
        for (const Scene::Candidates::Item& item : scratch->candidates.items) if (!fn(item)) return;
      }, f.c, dir, config_.z, row.slope, max_t, &s);
    }
    if (seen) s.z /= row.den;  // -> depth
    writePixel(s.z, s.rgb, s.shade, f.gain, state, u, v, out);
  }
}

void CameraRenderer::writePixel(double depth, const float rgb[3], float shade, float gain, uint32_t* rng_state,
                                int u, int v, RgbdImage* out) const {
  const CameraConfig& cfg = config_;
  const float atten = static_cast<float>(1.0 / (1.0 + 0.006 * depth * depth));
  const float k = gain * shade * atten;
  const float n_rgb = gauss_[xorshift(rng_state) & (kGaussTable - 1)] * static_cast<float>(cfg.rgb_noise);
  const size_t i = static_cast<size_t>(v) * out->width + u;
  uint8_t* px = &out->rgb[3 * i];
  for (int ch = 0; ch < 3; ++ch) px[ch] = static_cast<uint8_t>(std::clamp(rgb[ch] * k + n_rgb, 0.f, 255.f));
  uint16_t mm = 0;
  if (depth >= cfg.depth_min && depth <= cfg.depth_max) {
    const double sigma = cfg.depth_noise_a + cfg.depth_noise_b * depth * depth;
    const double z = depth + sigma * gauss_[xorshift(rng_state) & (kGaussTable - 1)];
    mm = static_cast<uint16_t>(std::clamp(std::lround(z * 1000.0), 1L, 65535L));
  }
  out->depth_mm[i] = mm;
}

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
