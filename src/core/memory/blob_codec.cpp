#include "blob_codec.h"

#include <cstring>
#include <type_traits>

namespace splam_mm {
namespace core {
namespace blob {
namespace {

constexpr uint8_t kFormat = 1;

class Writer {
 public:
  explicit Writer(size_t reserve) { out_.reserve(reserve); out_.push_back(kFormat); }
  template <typename T>
  void put(T v) {
    static_assert(std::is_trivially_copyable<T>::value, "POD only");
    const size_t n = out_.size();
    out_.resize(n + sizeof(T));
    std::memcpy(out_.data() + n, &v, sizeof(T));
  }
  void putBytes(const std::vector<uint8_t>& b) { out_.insert(out_.end(), b.begin(), b.end()); }
  std::vector<uint8_t> take() { return std::move(out_); }

 private:
  std::vector<uint8_t> out_;
};

class Reader {
 public:
  Reader(const void* data, size_t size) : p_(static_cast<const uint8_t*>(data)), end_(p_ + size) {
    uint8_t format = 0;
    ok_ = data != nullptr && get(&format) && format == kFormat;
  }
  template <typename T>
  bool get(T* v) {
    if (static_cast<size_t>(end_ - p_) < sizeof(T)) return ok_ = false;
    std::memcpy(v, p_, sizeof(T));
    p_ += sizeof(T);
    return true;
  }
  bool getBytes(size_t n, std::vector<uint8_t>* b) {
    if (static_cast<size_t>(end_ - p_) < n) return ok_ = false;
    b->assign(p_, p_ + n);
    p_ += n;
    return true;
  }
  size_t remaining() const { return static_cast<size_t>(end_ - p_); }
  bool ok() const { return ok_; }
  bool done() const { return ok_ && p_ == end_; }

 private:
  const uint8_t* p_;
  const uint8_t* end_;
  bool ok_ = true;
};

void putPose(Writer* w, const Pose2D& p) { w->put(p.x); w->put(p.y); w->put(p.theta); }
bool getPose(Reader* r, Pose2D* p) {
  double x, y, t;
  if (!(r->get(&x) && r->get(&y) && r->get(&t))) return false;
  *p = Pose2D(x, y, t);
  return true;
}

}  // namespace

std::vector<uint8_t> encodeScan(const LaserScan2D& scan) {
  Writer w(1 + 32 + scan.points.size() * 8);
  putPose(&w, scan.laser_pose);
  w.put(scan.max_range);
  w.put(static_cast<uint32_t>(scan.points.size()));
  for (const auto& p : scan.points) { w.put(p.x()); w.put(p.y()); }
  return w.take();
}

bool decodeScan(const void* data, size_t size, LaserScan2D* scan) {
  Reader r(data, size);
  uint32_t n = 0;
  if (!r.ok() || !getPose(&r, &scan->laser_pose) || !r.get(&scan->max_range) || !r.get(&n)) return false;
  if (r.remaining() != size_t(n) * 8) return false;
  scan->points.resize(n);
  for (auto& p : scan->points) { r.get(&p.x()); r.get(&p.y()); }
  return r.done();
}

std::vector<uint8_t> encodeCamera(const CameraModel& c) {
  Writer w(1 + 4 * 8 + 8 + 7 * 8);
  w.put(c.fx); w.put(c.fy); w.put(c.cx); w.put(c.cy);
  w.put(static_cast<int32_t>(c.width)); w.put(static_cast<int32_t>(c.height));
  const auto& q = c.local_transform.rotation();
  const auto& t = c.local_transform.translation();
  w.put(q.w()); w.put(q.x()); w.put(q.y()); w.put(q.z());
  w.put(t.x()); w.put(t.y()); w.put(t.z());
  return w.take();
}

bool decodeCamera(const void* data, size_t size, CameraModel* c) {
  Reader r(data, size);
  int32_t wdt = 0, hgt = 0;
  double qw, qx, qy, qz, tx, ty, tz;
  if (!(r.ok() && r.get(&c->fx) && r.get(&c->fy) && r.get(&c->cx) && r.get(&c->cy) && r.get(&wdt) &&
        r.get(&hgt) && r.get(&qw) && r.get(&qx) && r.get(&qy) && r.get(&qz) && r.get(&tx) &&
        r.get(&ty) && r.get(&tz))) {
    return false;
  }
  c->width = wdt;
  c->height = hgt;
  c->local_transform = Rigid3(Eigen::Quaterniond(qw, qx, qy, qz), Eigen::Vector3d(tx, ty, tz));
  return r.done();
}

std::vector<uint8_t> encodeWords(const std::vector<VisualWord>& words) {
  const size_t desc = words.empty() ? 0 : words.front().descriptor.size();
  Writer w(5 + words.size() * (50 + desc));
  w.put(static_cast<uint32_t>(words.size()));
  for (const auto& v : words) {
    w.put(v.word_id);
    w.put(v.keypoint.x); w.put(v.keypoint.y); w.put(v.keypoint.size);
    w.put(v.keypoint.angle); w.put(v.keypoint.response); w.put(v.keypoint.octave);
    w.put(v.point.x()); w.put(v.point.y()); w.put(v.point.z());
    w.put(static_cast<uint8_t>(v.has_point));
    w.put(static_cast<uint16_t>(v.descriptor.size()));
    w.putBytes(v.descriptor);
  }
  return w.take();
}

bool decodeWords(const void* data, size_t size, std::vector<VisualWord>* words) {
  Reader r(data, size);
  uint32_t n = 0;
  if (!r.ok() || !r.get(&n) || n > size) return false;
  words->resize(n);
  for (auto& v : *words) {
    uint8_t has_point = 0;
    uint16_t len = 0;
    if (!(r.get(&v.word_id) && r.get(&v.keypoint.x) && r.get(&v.keypoint.y) &&
          r.get(&v.keypoint.size) && r.get(&v.keypoint.angle) && r.get(&v.keypoint.response) &&
          r.get(&v.keypoint.octave) && r.get(&v.point.x()) && r.get(&v.point.y()) &&
          r.get(&v.point.z()) && r.get(&has_point) && r.get(&len) && r.getBytes(len, &v.descriptor))) {
      return false;
    }
    v.has_point = has_point != 0;
  }
  return r.done();
}

std::vector<uint8_t> encodeInformation(const Eigen::Matrix3d& m) {
  Writer w(1 + 48);
  w.put(m(0, 0)); w.put(m(0, 1)); w.put(m(0, 2)); w.put(m(1, 1)); w.put(m(1, 2)); w.put(m(2, 2));
  return w.take();
}

bool decodeInformation(const void* data, size_t size, Eigen::Matrix3d* m) {
  Reader r(data, size);
  double a, b, c, d, e, f;
  if (!(r.ok() && r.get(&a) && r.get(&b) && r.get(&c) && r.get(&d) && r.get(&e) && r.get(&f))) return false;
  *m << a, b, c, b, d, e, c, e, f;
  return r.done();
}

}  // namespace blob
}  // namespace core
}  // namespace splam_mm
