#include "splam_mm/core/laser/carmen_log.h"

#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include "splam_mm/core/common/input_file.h"

namespace splam_mm {
namespace core {
namespace {

Status lineError(int line, const std::string& what) {
  return Status(StatusCode::kCorrupt, "line " + std::to_string(line) + ": " + what);
}

// Reads doubles one by one; remembers the first failure.
class Fields {
 public:
  explicit Fields(std::istringstream* in) : in_(in) {}
  bool next(double* v) {
    std::string tok;
    if (!(*in_ >> tok)) return false;
    char* end = nullptr;
    *v = std::strtod(tok.c_str(), &end);
    return end != tok.c_str() && *end == '\0';
  }
  bool nextCount(int* n, int max) {
    double v = 0.0;
    if (!next(&v) || v < 1 || v > max || v != std::floor(v)) return false;
    *n = static_cast<int>(v);
    return true;
  }

 private:
  std::istringstream* in_;
};

bool readRanges(Fields* f, int n, std::vector<float>* ranges) {
  ranges->resize(n);
  for (int i = 0; i < n; ++i) {
    double r = 0.0;
    if (!f->next(&r)) return false;
    (*ranges)[i] = static_cast<float>(r);
  }
  return true;
}

bool readPose(Fields* f, Pose2D* p) {
  double x, y, t;
  if (!f->next(&x) || !f->next(&y) || !f->next(&t)) return false;
  // 1e6 m: far beyond any indoor or outdoor log; 1e300 would overflow the odometry noise model.
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(t)) return false;
  if (std::abs(x) > 1e6 || std::abs(y) > 1e6 || std::abs(t) > 1e6) return false;
  *p = Pose2D(x, y, t);
  return true;
}

Status parseFlaser(Fields* f, int line, CarmenScan* s) {
  int n = 0;
  if (!f->nextCount(&n, 100000)) return lineError(line, "FLASER: bad reading count");
  if (!readRanges(f, n, &s->ranges)) return lineError(line, "FLASER: expected " + std::to_string(n) + " ranges");
  if (!readPose(f, &s->pose) || !readPose(f, &s->odom)) return lineError(line, "FLASER: bad pose fields");
  if (!f->next(&s->stamp)) return lineError(line, "FLASER: missing timestamp");
  if (!std::isfinite(s->stamp)) return lineError(line, "FLASER: timestamp is not finite");
  // After the timestamp come the host name and the logger's timestamp: a number here means the
  // line has more ranges than its count says (the rest would be read as poses).
  double extra = 0.0;
  if (f->next(&extra)) {
    return lineError(line, "FLASER: more values than " + std::to_string(n) +
                               " ranges + 6 pose fields + timestamp (a wrong reading count?)");
  }
  const bool odd = (n % 2) == 1;
  s->angle_min = -M_PI / 2;
  s->angle_increment = M_PI / (odd ? std::max(1, n - 1) : n);
  s->max_range = 0.0;
  return Status::Ok();
}

Status parseRobotLaser(Fields* f, int line, CarmenScan* s) {
  double type, start, fov, res, max_range, accuracy, remission_mode;
  if (!f->next(&type) || !f->next(&start) || !f->next(&fov) || !f->next(&res) || !f->next(&max_range) ||
      !f->next(&accuracy) || !f->next(&remission_mode)) {
    return lineError(line, "ROBOTLASER1: bad header fields");
  }
  int n = 0;
  if (!f->nextCount(&n, 100000)) return lineError(line, "ROBOTLASER1: bad reading count");
  if (!readRanges(f, n, &s->ranges)) return lineError(line, "ROBOTLASER1: expected " + std::to_string(n) + " ranges");
  double m = 0.0;
  if (!f->next(&m) || m < 0 || m > 100000) return lineError(line, "ROBOTLASER1: bad remission count");
  for (int i = 0; i < static_cast<int>(m); ++i) {
    double v;
    if (!f->next(&v)) return lineError(line, "ROBOTLASER1: missing remission values");
  }
  if (!readPose(f, &s->pose) || !readPose(f, &s->odom)) return lineError(line, "ROBOTLASER1: bad pose fields");
  double skip;
  for (int i = 0; i < 5; ++i) {
    if (!f->next(&skip)) return lineError(line, "ROBOTLASER1: missing velocity fields");
  }
  if (!f->next(&s->stamp)) return lineError(line, "ROBOTLASER1: missing timestamp");
  if (!std::isfinite(s->stamp)) return lineError(line, "ROBOTLASER1: timestamp is not finite");
  if (!std::isfinite(start) || !std::isfinite(res) || res <= 0.0) {
    return lineError(line, "ROBOTLASER1: bad angular resolution");
  }
  s->angle_min = start;
  s->angle_increment = res;
  s->max_range = max_range;
  return Status::Ok();
}

}  // namespace

Status parseCarmenLine(const std::string& text, int line, CarmenScan* scan) {
  std::istringstream in(text);
  std::string tag;
  if (!(in >> tag)) return Status(StatusCode::kNotFound, "empty line");
  Fields f(&in);
  CarmenScan s;
  s.line = line;
  Status st;
  if (tag == "FLASER") {
    st = parseFlaser(&f, line, &s);
  } else if (tag == "ROBOTLASER1") {
    st = parseRobotLaser(&f, line, &s);
  } else {
    return Status(StatusCode::kNotFound, "not a laser line");
  }
  if (st.ok()) *scan = std::move(s);
  return st;
}

Status parseCarmenOdom(const std::string& text, int line, Pose2D* pose) {
  std::istringstream in(text);
  std::string tag;
  if (!(in >> tag) || tag != "ODOM") return Status(StatusCode::kNotFound, "not an ODOM line");
  Fields f(&in);
  if (!readPose(&f, pose)) return lineError(line, "ODOM: bad pose fields");
  return Status::Ok();
}

Status readCarmenLog(const std::string& path, std::vector<CarmenScan>* scans,
                     const CarmenReadOptions& options) {
  scans->clear();
  const Status checked = checkInputFile(path, "CARMEN log");
  if (!checked.ok()) return checked;
  gzFile file = gzopen(path.c_str(), "rb");  // also reads uncompressed files
  if (!file) return Status(StatusCode::kNotFound, "cannot open CARMEN log " + path);
  std::string line;
  char buf[8192];
  int line_number = 0;
  Status result;
  std::vector<Pose2D> pending;  // ODOM poses since the last laser line
  bool eof = false;
  while (!eof) {
    line.clear();
    bool got = false;
    while (gzgets(file, buf, sizeof(buf))) {
      got = true;
      line += buf;
      if (!line.empty() && line.back() == '\n') break;
    }
    if (!got) break;
    eof = line.empty() || line.back() != '\n';
    ++line_number;
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    CarmenScan s;
    Status st = parseCarmenLine(line, line_number, &s);
    bool odom_line = false;
    if (st.code() == StatusCode::kNotFound) {
      Pose2D odom;
      st = parseCarmenOdom(line, line_number, &odom);
      odom_line = st.ok();
      if (odom_line) pending.push_back(odom);
    }
    if (st.code() == StatusCode::kNotFound || odom_line) continue;
    if (!st.ok()) {
      result = Status(st.code(), path + ": " + st.message());
      break;
    }
    s.odom_before = std::move(pending);
    pending.clear();
    scans->push_back(std::move(s));
    if (options.max_scans > 0 && scans->size() >= options.max_scans) break;
  }
  int err = 0;
  const char* msg = gzerror(file, &err);
  if (result.ok() && err != Z_OK && err != Z_STREAM_END) {
    result = Status(StatusCode::kCorrupt, path + ": decompression failed: " + msg);
  }
  gzclose(file);
  return result;
}

namespace {

bool hasFlaserGeometry(const CarmenScan& s) {
  const int n = static_cast<int>(s.ranges.size());
  const double inc = M_PI / ((n % 2) == 1 ? std::max(1, n - 1) : n);
  return s.max_range == 0.0 && s.angle_min == -M_PI / 2 && s.angle_increment == inc;
}

void printPose(std::FILE* f, const Pose2D& p) { std::fprintf(f, " %.17g %.17g %.17g", p.x, p.y, p.theta); }

void writeScanLine(std::FILE* f, const CarmenScan& s) {
  const bool flaser = hasFlaserGeometry(s);
  const size_t n = s.ranges.size();
  if (flaser) {
    std::fprintf(f, "FLASER %zu", n);
  } else {  // type, start, field of view, resolution, max range, accuracy, remission mode
    std::fprintf(f, "ROBOTLASER1 0 %.17g %.17g %.17g %.17g 0.01 0 %zu", s.angle_min,
                 s.angle_increment * static_cast<double>(n > 0 ? n - 1 : 0), s.angle_increment,
                 s.max_range, n);
  }
  for (float r : s.ranges) std::fprintf(f, " %.9g", r);
  if (!flaser) std::fprintf(f, " 0");  // no remissions
  printPose(f, s.pose);
  printPose(f, s.odom);
  if (!flaser) std::fprintf(f, " 0 0 0 0 0");  // velocities and safety distances
  std::fprintf(f, " %.17g splam_mm %.17g\n", s.stamp, s.stamp);
}

}  // namespace

Status writeCarmenLog(const std::string& path, const std::vector<CarmenScan>& scans) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "w"), &std::fclose);
  if (!f) return Status(StatusCode::kIoError, "cannot write '" + path + "'");
  std::fprintf(f.get(), "# written by splam_mm (writeCarmenLog): %zu laser lines, no ODOM lines\n",
               scans.size());
  for (const CarmenScan& s : scans) writeScanLine(f.get(), s);
  if (std::ferror(f.get()) || std::fflush(f.get()) != 0) {
    return Status(StatusCode::kIoError, "writing '" + path + "' failed");
  }
  return Status::Ok();
}

LaserScan2D toLaserScan(const CarmenScan& scan, double max_usable_range, double min_range) {
  LaserScan2D out;
  double limit = max_usable_range;
  if (scan.max_range > 0.0) limit = std::min(limit, scan.max_range);
  out.max_range = static_cast<float>(limit);
  out.points.reserve(scan.ranges.size());
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    if (!std::isfinite(r) || r <= min_range || r >= limit) continue;
    const double a = scan.angle_min + scan.angle_increment * static_cast<double>(i);
    out.points.emplace_back(static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a)));
  }
  return out;
}

}  // namespace core
}  // namespace splam_mm
