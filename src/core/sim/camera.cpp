// RGB-D rendering of the 2.5D scene by ray casting, one horizontal ray per image column. The camera
// is level, so column u sees the vertical plane through the optical centre and the direction
// D = forward + xn * right (xn = (u - cx) / fx); a surface at ray parameter z is at depth z, and
// row v sees height h = z_cam - yn * z (yn = (v - cy) / fy). Every pixel's world point is computed
// exactly, so textures are perspective-correct on walls, floor and ceiling.
#include <algorithm>
#include <cmath>
#include <string>

#include "splam_mm/core/sim/sensors.h"

namespace splam_mm {
namespace core {
namespace sim {
namespace {

constexpr int kGaussTable = 1 << 16;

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
  if (!(rate > 0.0 && rate <= 120.0)) return bad("camera/rate", "must be in (0, 120] Hz");
  if (!(depth_min >= 0.0 && depth_max > depth_min && depth_max <= 65.0))
    return bad("camera/depth_min, depth_max", "need 0 <= depth_min < depth_max <= 65 m (16-bit mm)");
  if (!(depth_noise_a >= 0.0 && depth_noise_b >= 0.0 && depth_noise_a < 1.0 && depth_noise_b < 1.0))
    return bad("camera/depth_noise_a,b", "must be in [0, 1)");
  if (!(rgb_noise >= 0.0 && rgb_noise <= 64.0)) return bad("camera/rgb_noise", "must be in [0, 64]");
  if (!(render_distance > depth_max && render_distance <= 1000.0)) return bad("camera/render_distance", "must be in (depth_max, 1000] m");
  return Status::Ok();
}

CameraModel CameraConfig::model() const {
  CameraModel m;
  m.width = width;
  m.height = height;
  m.fx = fx > 0.0 ? fx : 0.5 * width / std::tan(0.5 * hfov_deg * M_PI / 180.0);
  m.fy = fy > 0.0 ? fy : m.fx;
  m.cx = cx >= 0.0 ? cx : 0.5 * (width - 1);
  m.cy = cy >= 0.0 ? cy : 0.5 * (height - 1);
  // Optical frame (z forward, x right, y down) in base_link: R = Rz(yaw) * [0 0 1; -1 0 0; 0 -1 0].
  Eigen::Matrix3d optical;
  optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3d r = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * optical;
  m.local_transform = Rigid3(Eigen::Quaterniond(r), Eigen::Vector3d(x, y, z));
  return m;
}

CameraRenderer::CameraRenderer(const CameraConfig& config, uint32_t seed)
    : config_(config), model_(config.model()), rng_(seed), gauss_(kGaussTable) {
  std::normal_distribution<float> n(0.f, 1.f);
  for (float& g : gauss_) g = n(rng_);
}

void CameraRenderer::render(const Scene& scene, const Pose2D& base_pose, double exposure, RgbdImage* out) {
  out->width = config_.width;
  out->height = config_.height;
  out->rgb.resize(3 * static_cast<size_t>(out->width) * out->height);
  out->depth_mm.resize(static_cast<size_t>(out->width) * out->height);
  const Pose2D cam = sensorPose(base_pose, config_.x, config_.y, config_.yaw);
  const Eigen::Vector2d c = cam.translation();
  const Eigen::Vector2d forward(std::cos(cam.theta), std::sin(cam.theta));
  const Eigen::Vector2d right(std::sin(cam.theta), -std::cos(cam.theta));
  uint32_t state = static_cast<uint32_t>(rng_()) | 1u;  // one draw per frame: deterministic
  for (int u = 0; u < config_.width; ++u) {
    const double xn = (u - model_.cx) / model_.fx;
    renderColumn(scene, u, c, forward + xn * right, exposure, &state, out);
  }
}

void CameraRenderer::renderColumn(const Scene& scene, int u, const Eigen::Vector2d& c,
                                  const Eigen::Vector2d& dir, double exposure, uint32_t* rng_state,
                                  RgbdImage* out) {
  const CameraConfig& cfg = config_;
  scene.castRay(c, dir, cfg.render_distance, &hits_);
  const double zc = cfg.z, ceil_h = scene.ceilingHeight();
  const Texture& floor_tex = scene.textures().get(scene.floorTexture());
  const Texture& ceil_tex = scene.textures().get(scene.ceilingTexture());
  const int W = out->width;
  const float gain = static_cast<float>(exposure);
  for (int v = 0; v < out->height; ++v) {
    const double yn = (v - model_.cy) / model_.fy;
    const double z_floor = yn > 1e-9 ? zc / yn : 1e30;
    const double z_ceil = yn < -1e-9 ? (zc - ceil_h) / yn : 1e30;
    const double z_plane = std::min(z_floor, z_ceil);
    Surface s;
    bool found = false;
    for (const RayHit& h : hits_) {
      if (h.z_in > z_plane) break;
      const double hz = zc - yn * h.z_in;
      if (hz >= h.bottom && hz < h.top) {
        s.z = h.z_in;
        s.shade = h.shade;
        sampleWall(scene, h, hz, &s);
        found = true;
        break;
      }
      if (h.solid && yn > 1e-9 && hz >= h.top) {
        const double z_top = (zc - h.top) / yn;
        if (z_top <= h.z_out) {
          const Eigen::Vector2d p = c + z_top * dir;
          s.z = z_top;
          scene.textures().get(h.texture).sample(p.x(), p.y(), s.rgb);
          found = true;
          break;
        }
      }
    }
    if (!found && z_plane <= cfg.render_distance) {
      const Eigen::Vector2d p = c + z_plane * dir;
      s.z = z_plane;
      s.shade = z_floor < z_ceil ? 0.95f : 1.0f;
      (z_floor < z_ceil ? floor_tex : ceil_tex).sample(p.x(), p.y(), s.rgb);
    }
    // Lighting, exposure, sensor noise.
    const float atten = static_cast<float>(1.0 / (1.0 + 0.006 * s.z * s.z));
    const float k = gain * s.shade * atten;
    const float n_rgb = gauss_[xorshift(rng_state) & (kGaussTable - 1)] * static_cast<float>(cfg.rgb_noise);
    uint8_t* px = &out->rgb[3 * (static_cast<size_t>(v) * W + u)];
    for (int ch = 0; ch < 3; ++ch) px[ch] = static_cast<uint8_t>(std::clamp(s.rgb[ch] * k + n_rgb, 0.f, 255.f));
    uint16_t mm = 0;
    if (s.z >= cfg.depth_min && s.z <= cfg.depth_max) {
      const double sigma = cfg.depth_noise_a + cfg.depth_noise_b * s.z * s.z;
      const double z = s.z + sigma * gauss_[xorshift(rng_state) & (kGaussTable - 1)];
      mm = static_cast<uint16_t>(std::clamp(std::lround(z * 1000.0), 1L, 65535L));
    }
    out->depth_mm[static_cast<size_t>(v) * W + u] = mm;
  }
}

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
