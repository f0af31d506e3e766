#include "splam_mm/core/optimization/pose_graph_io.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <vector>

#include "splam_mm/core/common/input_file.h"

namespace splam_mm {
namespace core {

const char* graphFormatName(GraphFormat format) {
  switch (format) {
    case GraphFormat::kAuto: return "auto";
    case GraphFormat::kG2o: return "g2o";
    case GraphFormat::kToro: return "toro";
    case GraphFormat::kIsam: return "isam";
    case GraphFormat::kPoseList: return "poses";
  }
  return "unknown";
}

namespace {

Status lineError(const std::string& path, int line, const std::string& what) {
  return Status(StatusCode::kCorrupt, path + ":" + std::to_string(line) + ": " + what);
}

// Plausibility bounds of a record's values (see pose_graph_io.h): beyond them a graph is corrupt or
// hostile, and its chi2 or Gauss-Newton steps would overflow doubles.
constexpr double kMaxTranslation = 1e6;   // m, poses and measurements
constexpr double kMaxAngle = 1e3;         // rad (files may carry unnormalized angles)
constexpr double kMaxInformation = 1e15;  // per entry of the 3x3 information (sigma >= ~3e-8 m)

/** Reads n numbers; on failure *why says which token and why. */
bool readNumbers(std::istringstream* in, int n, std::vector<double>* v, std::string* why) {
  v->clear();
  std::string tok;
  for (int i = 0; i < n; ++i) {
    if (!(*in >> tok)) {
      *why = "expected " + std::to_string(n) + " values, found " + std::to_string(i);
      return false;
    }
    char* end = nullptr;
    const double d = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0') {
      *why = "value '" + tok + "' is not a number";
      return false;
    }
    if (!std::isfinite(d)) {
      *why = "value '" + tok + "' is not finite";
      return false;
    }
    v->push_back(d);
  }
  return true;
}

/** Checks x y theta against the bounds; `what` names them in the message. */
bool plausiblePose(const std::vector<double>& v, const std::string& what, std::string* why) {
  if (std::abs(v[0]) > kMaxTranslation || std::abs(v[1]) > kMaxTranslation) {
    *why = what + " translation beyond " + std::to_string(static_cast<long long>(kMaxTranslation)) + " m";
    return false;
  }
  if (std::abs(v[2]) > kMaxAngle) {
    *why = what + " angle beyond " + std::to_string(static_cast<long long>(kMaxAngle)) + " rad";
    return false;
  }
  return true;
}

/** A vertex id: a decimal integer in [0, INT64_MAX]; on failure *why says what is wrong. */
bool readId(std::istringstream* in, NodeId* id, std::string* why) {
  std::string tok;
  if (!(*in >> tok)) {
    *why = "missing vertex id";
    return false;
  }
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(tok.c_str(), &end, 10);
  if (end == tok.c_str() || *end != '\0') {
    *why = "vertex id '" + tok + "' is not an integer";
    return false;
  }
  if (errno == ERANGE || v > std::numeric_limits<NodeId>::max()) {
    *why = "vertex id '" + tok + "' does not fit in a 64-bit signed integer";
    return false;
  }
  if (v < 0) {
    *why = "vertex id '" + tok + "' is negative";
    return false;
  }
  *id = static_cast<NodeId>(v);
  return true;
}

GraphFormat detect(const std::string& path) {
  std::ifstream in(path);
  std::string line, tag;
  bool edge2 = false;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    if (!(ss >> tag) || tag[0] == '#') continue;
    if (tag == "VERTEX_SE2" || tag == "EDGE_SE2") return GraphFormat::kG2o;
    if (tag == "VERTEX2") return GraphFormat::kToro;
    if (tag == "ODOMETRY") return GraphFormat::kIsam;
    if (tag == "EDGE2") edge2 = true;
    if (std::isdigit(static_cast<unsigned char>(tag[0])) && !edge2) return GraphFormat::kPoseList;
  }
  return edge2 ? GraphFormat::kIsam : GraphFormat::kG2o;
}

// Information of an edge line in the file's convention.
Eigen::Matrix3d information(GraphFormat f, const std::vector<double>& v) {
  Eigen::Matrix3d m;
  if (f == GraphFormat::kG2o) {
    m << v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5];
  } else if (f == GraphFormat::kToro) {  // ff fs ss rr fr sr
    m << v[0], v[1], v[4], v[1], v[2], v[5], v[4], v[5], v[3];
  } else {  // iSAM: upper-triangular square root R (sxx sxy sxt syy syt stt), info = R^T R
    Eigen::Matrix3d r;
    r << v[0], v[1], v[2], 0, v[3], v[4], 0, 0, v[5];
    m = r.transpose() * r;
  }
  return m;
}

struct Parser {
  std::string path;
  GraphFormat format;
  PoseGraph2D* graph;
  std::set<NodeId> declared;
  std::vector<int> edge_lines;

  Status line(const std::string& text, int n) {
    std::istringstream in(text);
    std::string tag;
    if (!(in >> tag) || tag[0] == '#') return Status::Ok();
    std::vector<double> v;
    NodeId a = 0;
    std::string why;
    if (format == GraphFormat::kPoseList) {
      std::istringstream again(text);
      if (!readId(&again, &a, &why) || !readNumbers(&again, 3, &v, &why) || !plausiblePose(v, "pose", &why)) {
        return lineError(path, n, "expected: id x y theta: " + why);
      }
      return vertex(a, v, n);
    }
    const bool vertex_tag = (format == GraphFormat::kG2o && tag == "VERTEX_SE2") ||
                            (format == GraphFormat::kToro && tag == "VERTEX2");
    const bool edge_tag = (format == GraphFormat::kG2o && tag == "EDGE_SE2") ||
                          (format != GraphFormat::kG2o && tag == "EDGE2") ||
                          (format == GraphFormat::kIsam && tag == "ODOMETRY");
    if (vertex_tag) {
      if (!readId(&in, &a, &why) || !readNumbers(&in, 3, &v, &why) || !plausiblePose(v, "pose", &why)) {
        return lineError(path, n, tag + ": expected id x y theta: " + why);
      }
      return vertex(a, v, n);
    }
    if (edge_tag) return edge(&in, tag, n);
    if (tag == "FIX") return Status::Ok();
    return lineError(path, n, "unsupported record '" + tag + "' for format " + graphFormatName(format));
  }

  Status edge(std::istringstream* in, const std::string& tag, int n) {
    NodeId a = 0, b = 0;
    std::vector<double> v;
    std::string why;
    if (!readId(in, &a, &why) || !readId(in, &b, &why)) {
      return lineError(path, n, tag + ": expected two vertex ids: " + why);
    }
    if (a == b) return lineError(path, n, tag + ": edge from a vertex to itself");
    if (!readNumbers(in, 9, &v, &why)) {
      return lineError(path, n, tag + ": expected 3 measurement and 6 information values: " + why);
    }
    if (!plausiblePose(v, "measurement", &why)) return lineError(path, n, tag + ": " + why);
    const Eigen::Matrix3d info = information(format, std::vector<double>(v.begin() + 3, v.end()));
    if (!info.allFinite() || info.cwiseAbs().maxCoeff() > kMaxInformation) {
      return lineError(path, n, tag + ": information entry beyond 1e15 (or not finite)");
    }
    const bool consecutive = (a < b ? b - a : a - b) == 1;  // ids are >= 0: no overflow
    Link l(a, b, consecutive ? LinkType::kNeighbor : LinkType::kLoopClosure, Pose2D(v[0], v[1], v[2]), info);
    if (!isValidConstraint(l, &why)) return lineError(path, n, tag + ": " + why);
    graph->links.push_back(l);
    edge_lines.push_back(n);
    return Status::Ok();
  }

  Status vertex(NodeId id, const std::vector<double>& v, int n) {
    if (!declared.insert(id).second) return lineError(path, n, "vertex " + std::to_string(id) + " declared twice");
    graph->poses[id] = Pose2D(v[0], v[1], v[2]);
    return Status::Ok();
  }
};

}  // namespace

void chainMissingPoses(PoseGraph2D* graph) {
  std::map<NodeId, std::vector<const Link*>> adj;
  std::set<NodeId> ids;
  for (const Link& l : graph->links) {
    adj[l.from].push_back(&l);
    adj[l.to].push_back(&l);
    ids.insert(l.from);
    ids.insert(l.to);
  }
  // Odometry first: spread along neighbor links only, then along every link.
  auto spread = [&](bool neighbors_only) {
    std::deque<NodeId> queue;
    for (const auto& kv : graph->poses) queue.push_back(kv.first);
    while (!queue.empty()) {
      const NodeId u = queue.front();
      queue.pop_front();
      for (const Link* l : adj[u]) {
        if (neighbors_only && !isNeighborLink(l->type)) continue;
        const NodeId v = l->from == u ? l->to : l->from;
        if (graph->poses.count(v)) continue;
        graph->poses[v] = l->from == u ? graph->poses[u] * l->transform : graph->poses[u] * l->transform.inverse();
        queue.push_back(v);
      }
    }
  };
  spread(true);
  spread(false);
  for (NodeId start : ids) {  // components without any known pose: smallest id at the origin
    if (graph->poses.count(start)) continue;
    graph->poses[start] = Pose2D();
    spread(true);
    spread(false);
  }
}

Status readPoseGraph(const std::string& path, GraphFormat format, PoseGraph2D* graph, GraphReadInfo* info) {
  const Status checked = checkInputFile(path, "pose graph");
  if (!checked.ok()) return checked;
  std::ifstream in(path);
  if (!in) return Status(StatusCode::kNotFound, "cannot open pose graph " + path);
  if (format == GraphFormat::kAuto) format = detect(path);
  PoseGraph2D g;
  Parser parser{path, format, &g, {}, {}};
  std::string text;
  int n = 0;
  while (std::getline(in, text)) {
    const Status st = parser.line(text, ++n);
    if (!st.ok()) return st;
  }
  const bool has_vertices = !parser.declared.empty();
  if (has_vertices) {
    for (size_t i = 0; i < g.links.size(); ++i) {
      const Link& l = g.links[i];
      if (!g.poses.count(l.from) || !g.poses.count(l.to)) {
        const NodeId missing = g.poses.count(l.from) ? l.to : l.from;
        return lineError(path, parser.edge_lines[i], "edge to unknown vertex " + std::to_string(missing));
      }
    }
  } else {
    chainMissingPoses(&g);
  }
  if (info) {
    info->format = format;
    info->vertices_read = parser.declared.size();
    info->chained = !has_vertices && !g.links.empty();
  }
  *graph = std::move(g);
  return Status::Ok();
}

Status writeG2o(const std::string& path, const PoseGraph2D& graph) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return Status(StatusCode::kIoError, "cannot write " + path);
  for (const auto& kv : graph.poses) {
    std::fprintf(f, "VERTEX_SE2 %lld %.17g %.17g %.17g\n", static_cast<long long>(kv.first), kv.second.x, kv.second.y,
                 kv.second.theta);
  }
  for (const Link& l : graph.links) {
    const Eigen::Matrix3d& m = l.information;
    std::fprintf(f, "EDGE_SE2 %lld %lld %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
                 static_cast<long long>(l.from), static_cast<long long>(l.to), l.transform.x, l.transform.y,
                 l.transform.theta, m(0, 0), m(0, 1), m(0, 2), m(1, 1), m(1, 2), m(2, 2));
  }
  const bool ok = std::fflush(f) == 0;
  return std::fclose(f) == 0 && ok ? Status::Ok() : Status(StatusCode::kIoError, "error writing " + path);
}

}  // namespace core
}  // namespace splam_mm
