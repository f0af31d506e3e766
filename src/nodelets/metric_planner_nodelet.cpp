#include "metric_planner_nodelet.h"

#include <cmath>

#include <geometry_msgs/Twist.h>
#include <nav_msgs/Path.h>
#include <pluginlib/class_list_macros.hpp>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2/exceptions.h>
#include <visualization_msgs/Marker.h>

#include "splam_mm/bridge/msg_conversions.h"
#include "splam_mm/bridge/planning_params.h"

namespace splam_mm {
namespace nodelets {
namespace {

core::Pose2D fromPoseMsg(const geometry_msgs::Pose& p) {
  const auto& q = p.orientation;
  return core::Pose2D(p.position.x, p.position.y,
                      std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z)));
}

// Points of a cloud in a (level) base-like frame -> map frame x, y; z (height above the floor) kept.
std::vector<Eigen::Vector3d> cloudInMap(const sensor_msgs::PointCloud2& cloud, const core::Pose2D& sensor) {
  std::vector<Eigen::Vector3d> out;
  if (cloud.width * cloud.height == 0) return out;
  try {
    sensor_msgs::PointCloud2ConstIterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z");
    for (; x != x.end(); ++x, ++y, ++z) {
      if (!std::isfinite(*x) || !std::isfinite(*y) || !std::isfinite(*z)) continue;
      const Eigen::Vector2d p = sensor.transformPoint(Eigen::Vector2d(*x, *y));
      out.emplace_back(p.x(), p.y(), *z);
    }
  } catch (const std::runtime_error&) {
    out.clear();  // no x/y fields: ignored (the caller warns)
  }
  return out;
}

geometry_msgs::Pose toPoseMsg(const core::Pose2D& p) {
  geometry_msgs::Pose m;
  m.position.x = p.x;
  m.position.y = p.y;
  m.orientation.z = std::sin(p.theta / 2);
  m.orientation.w = std::cos(p.theta / 2);
  return m;
}

}  // namespace

MetricPlannerNodelet::~MetricPlannerNodelet() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void MetricPlannerNodelet::onInit() {
  ros::NodeHandle& nh = getNodeHandle();
  ros::NodeHandle& pnh = getPrivateNodeHandle();
  const bridge::RosParamSource params(pnh);
  bridge::MetricPlannerNodeletParams p;
  bridge::readMetricNodeletParams(params, &p);
  map_frame_ = p.map_frame;
  odom_frame_ = p.odom_frame;
  base_frame_ = p.base_frame;
  camera_frame_ = p.camera_frame;
  stale_timeout_ = p.stale_timeout;
  feedback_period_ = p.feedback_period;
  if (!(feedback_period_ > 0.0)) {
    NODELET_WARN("splam_mm/MetricPlanner: ~feedback_period %g s must be > 0: 0.2 s used", feedback_period_);
    feedback_period_ = 0.2;
  }
  core::Status s = bridge::readMetricConfig(params, &config_, &local_config_);
  if (s.ok()) s = params.status();
  if (s.ok()) s = local_.init(local_config_);
  if (s.ok()) {
    controller_ = core::MetricController(config_);
    s = controller_.init();
  }
  if (!s.ok()) {
    NODELET_ERROR("splam_mm/MetricPlanner: %s; the nodelet stays idle", s.message().c_str());
    return;
  }
  tf_buffer_.reset(new tf2_ros::Buffer());
  tf_listener_.reset(new tf2_ros::TransformListener(*tf_buffer_));
  cmd_pub_ = nh.advertise<geometry_msgs::Twist>("cmd_vel", 1);
  path_pub_ = nh.advertise<nav_msgs::Path>("metric_path", 1, true);
  costmap_pub_ = nh.advertise<nav_msgs::OccupancyGrid>("local_costmap", 1);
  footprint_pub_ = nh.advertise<visualization_msgs::Marker>("robot_footprint", 2);
  grid_sub_ = nh.subscribe<nav_msgs::OccupancyGrid>("map", 1, [this](const nav_msgs::OccupancyGrid::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    grid_ = m;
  });
  scan_sub_ = nh.subscribe<sensor_msgs::LaserScan>("scan", 1, [this](const sensor_msgs::LaserScan::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    scan_ = m;
  });
  obstacles_sub_ = nh.subscribe<sensor_msgs::PointCloud2>("obstacles", 1, [this](const sensor_msgs::PointCloud2::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    obstacles_ = m;
  });
  ground_sub_ = nh.subscribe<sensor_msgs::PointCloud2>("ground", 1, [this](const sensor_msgs::PointCloud2::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    ground_ = m;
  });
  simple_goal_sub_ = nh.subscribe("move_base_simple/goal", 1, &MetricPlannerNodelet::onSimpleGoal, this);
  server_.reset(new Server(nh, "move_base", false));
  server_->registerGoalCallback(boost::bind(&MetricPlannerNodelet::onGoal, this));
  server_->registerPreemptCallback(boost::bind(&MetricPlannerNodelet::onPreempt, this));
  server_->start();
  thread_ = std::thread([this] { loop(); });
  NODELET_INFO("splam_mm/MetricPlanner: robot radius %.2f m, max %.2f m/s, %.1f Hz",
               config_.local_planner.costmap.robot_radius, config_.local_planner.max_v,
               1.0 / config_.local_planner.control_period);
}

void MetricPlannerNodelet::onGoal() {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto goal = server_->acceptNewGoal();
  if (!goal) return;
  mailbox_.post(PendingGoal{goal->target_pose, true});
}

void MetricPlannerNodelet::onPreempt() {
  std::lock_guard<std::mutex> lock(mutex_);
  server_->setPreempted();
  mailbox_.cancel();  // also drops a goal accepted since the last control step
}

void MetricPlannerNodelet::onSimpleGoal(const geometry_msgs::PoseStamped::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (server_->isActive()) server_->setPreempted(move_base_msgs::MoveBaseResult(), "replaced by move_base_simple/goal");
  mailbox_.post(PendingGoal{*msg, false});
}

void MetricPlannerNodelet::loop() {
  ros::Rate rate(1.0 / config_.local_planner.control_period);
  while (!stop_ && ros::ok()) {
    controlStep();
    rate.sleep();
  }
}

bool MetricPlannerNodelet::lookup(const std::string& target, const std::string& source, const ros::Time& t,
                                  core::Pose2D* pose) {
  try {
    const std::string s = !source.empty() && source[0] == '/' ? source.substr(1) : source;
    *pose = bridge::fromTransform(tf_buffer_->lookupTransform(target, s, t).transform);
    return pose->isFinite();
  } catch (const tf2::TransformException& e) {
    NODELET_WARN_THROTTLE(10.0, "splam_mm/MetricPlanner: no tf %s -> %s: %s", target.c_str(), source.c_str(), e.what());
    return false;
  }
}

bool MetricPlannerNodelet::lookupAt(const std::string& source, const ros::Time& stamp, core::Pose2D* pose) {
  const std::string s = !source.empty() && source[0] == '/' ? source.substr(1) : source;
  try {
    *pose = bridge::fromTransform(tf_buffer_->lookupTransform(map_frame_, ros::Time(0), s, stamp, odom_frame_).transform);
    if (pose->isFinite()) return true;
  } catch (const tf2::TransformException& e) {  // e.g. a scan a tick newer than the odometry
    NODELET_DEBUG_THROTTLE(30.0, "splam_mm/MetricPlanner: %s at its stamp (%s): the latest pose is used", s.c_str(),
                           e.what());
  }
  return lookup(map_frame_, s, ros::Time(0), pose);
}

Eigen::Vector3d MetricPlannerNodelet::cameraInBase() {
  if (have_camera_) return camera_in_base_;
  try {
    const auto t = tf_buffer_->lookupTransform(base_frame_, camera_frame_, ros::Time(0)).transform.translation;
    camera_in_base_ = Eigen::Vector3d(t.x, t.y, t.z);
    have_camera_ = camera_in_base_.allFinite();
  } catch (const tf2::TransformException& e) {
    NODELET_WARN_THROTTLE(30.0, "splam_mm/MetricPlanner: no tf %s -> ~camera_frame %s (%s): depth ground points clear "
                          "their own cells only", base_frame_.c_str(), camera_frame_.c_str(), e.what());
  }
  return have_camera_ ? camera_in_base_ : Eigen::Vector3d::Constant(std::nan(""));
}

bool MetricPlannerNodelet::goalInMap(const geometry_msgs::PoseStamped& g, core::Pose2D* goal) {
  core::Pose2D frame;  // the goal's frame in the map frame
  const std::string& f = g.header.frame_id;
  if (f.empty() || f == map_frame_) {
    frame = core::Pose2D();
  } else if (!lookup(map_frame_, f, ros::Time(0), &frame)) {
    if (from_action_) server_->setAborted(move_base_msgs::MoveBaseResult(), "goal frame " + f + " unknown");
    return false;
  }
  *goal = frame * fromPoseMsg(g.pose);
  return true;
}

void MetricPlannerNodelet::takeRequests() {
  core::GoalMailbox<PendingGoal>::Taken t;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    t = mailbox_.take();
  }
  core::Pose2D goal;
  if (t.has_goal) from_action_ = t.goal.from_action;
  if (t.has_goal && goalInMap(t.goal.pose, &goal)) {
    const core::Status s = controller_.setGoal(goal);
    active_ = s.ok();
    if (!s.ok() && from_action_) server_->setAborted(move_base_msgs::MoveBaseResult(), s.message());
    if (!s.ok()) publish(0.0, 0.0);
  } else if (t.has_goal || t.cancel) {  // canceled, or a new goal in an unknown frame: the old one ended
    controller_.cancel();
    if (active_) publish(0.0, 0.0);
    active_ = false;
  }
}

void MetricPlannerNodelet::updateCostmaps(const core::Pose2D& robot) {
  nav_msgs::OccupancyGrid::ConstPtr grid;
  sensor_msgs::LaserScan::ConstPtr scan;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    grid.swap(grid_);
    scan.swap(scan_);
  }
  if (grid) {
    core::OccupancyGrid g;
    g.resolution = grid->info.resolution;
    g.width = static_cast<int>(grid->info.width);
    g.height = static_cast<int>(grid->info.height);
    g.origin_x = grid->info.origin.position.x;
    g.origin_y = grid->info.origin.position.y;
    g.cells.assign(grid->data.begin(), grid->data.end());
    core::Costmap c;
    const core::Status s = core::buildCostmap(g, config_.global_planner.costmap, &c);
    if (s.ok()) controller_.setGlobalCostmap(c);
    else NODELET_WARN_THROTTLE(5.0, "splam_mm/MetricPlanner: map unusable: %s", s.message().c_str());
  }
  local_.recenter(robot.x, robot.y);
  if (scan) {
    core::Pose2D laser;
    if (lookupAt(scan->header.frame_id, scan->header.stamp, &laser)) {
      core::PlanarScan p;
      p.sensor_pose = laser;
      p.angle_min = scan->angle_min;
      p.angle_increment = scan->angle_increment;
      p.range_min = scan->range_min;
      p.range_max = scan->range_max;
      p.ranges = scan->ranges;
      const core::Status s = local_.addScan(p);
      if (s.ok()) last_scan_stamp_ = scan->header.stamp;
      else NODELET_WARN_THROTTLE(5.0, "splam_mm/MetricPlanner: scan: %s", s.message().c_str());
    }
  }
  addClouds();
}

void MetricPlannerNodelet::addClouds() {
  sensor_msgs::PointCloud2::ConstPtr obstacles, ground;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    obstacles.swap(obstacles_);
    ground.swap(ground_);
  }
  std::vector<Eigen::Vector3d> o, g;
  core::Pose2D sensor;
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Constant(std::nan(""));
  if (obstacles && lookupAt(obstacles->header.frame_id, obstacles->header.stamp, &sensor)) o = cloudInMap(*obstacles, sensor);
  if (ground && lookupAt(ground->header.frame_id, ground->header.stamp, &sensor)) {
    g = cloudInMap(*ground, sensor);
    // The clouds are in the base frame (ObstacleDetection): the camera is at its mount there.
    const std::string f = !ground->header.frame_id.empty() && ground->header.frame_id[0] == '/'
                              ? ground->header.frame_id.substr(1) : ground->header.frame_id;
    const Eigen::Vector3d c = f == base_frame_ ? cameraInBase() : Eigen::Vector3d::Constant(std::nan(""));
    const Eigen::Vector2d xy = sensor.transformPoint(c.head<2>());
    viewpoint = Eigen::Vector3d(xy.x(), xy.y(), c.z());
  }
  if (!o.empty() || !g.empty()) local_.addDepthPoints(viewpoint, o, g);
}

void MetricPlannerNodelet::publish(double v, double w) {
  geometry_msgs::Twist t;
  t.linear.x = v_ = v;
  t.angular.z = w_ = w;
  cmd_pub_.publish(t);
}

void MetricPlannerNodelet::finish(const core::MetricCommand& c) {
  active_ = false;
  publish(0.0, 0.0);
  if (c.state == core::MetricState::kSucceeded) {
    NODELET_INFO("splam_mm/MetricPlanner: goal reached");
    if (from_action_ && server_->isActive()) server_->setSucceeded();
  } else {
    NODELET_WARN("splam_mm/MetricPlanner: goal failed: %s", c.reason.c_str());
    if (from_action_ && server_->isActive()) server_->setAborted(move_base_msgs::MoveBaseResult(), c.reason);
  }
}

void MetricPlannerNodelet::publishCostmap(const core::Costmap& c) {
  const ros::Time now = ros::Time::now();
  if (costmap_pub_.getNumSubscribers() == 0 || (now - last_costmap_pub_).toSec() < 1.0) return;
  last_costmap_pub_ = now;
  nav_msgs::OccupancyGrid g;
  g.header.stamp = now;
  g.header.frame_id = map_frame_;
  g.info.resolution = c.resolution;
  g.info.width = c.width;
  g.info.height = c.height;
  g.info.origin.position.x = c.origin_x;
  g.info.origin.position.y = c.origin_y;
  g.info.origin.orientation.w = 1.0;
  g.data.resize(c.cost.size());
  for (size_t i = 0; i < c.cost.size(); ++i) {  // costmap_2d's convention: 0..252 -> 0..98, 253 99, 254 100
    const uint8_t v = c.cost[i];
    g.data[i] = v == core::Costmap::kUnknownCost ? -1 : v >= core::Costmap::kLethal ? 100
              : v == core::Costmap::kInscribed ? 99 : static_cast<int8_t>(v * 98 / 252);
  }
  costmap_pub_.publish(g);
}

void MetricPlannerNodelet::publishFeedback(const core::Pose2D& robot) {
  const ros::Time now = ros::Time::now();
  if (!from_action_ || !server_->isActive() || (now - last_feedback_).toSec() < feedback_period_) return;
  last_feedback_ = now;
  move_base_msgs::MoveBaseFeedback f;
  f.base_position.header.stamp = now;
  f.base_position.header.frame_id = map_frame_;
  f.base_position.pose = toPoseMsg(robot);
  server_->publishFeedback(f);
}

void MetricPlannerNodelet::publishFootprint() {
  const ros::Time now = ros::Time::now();
  if (footprint_pub_.getNumSubscribers() == 0 || (now - last_footprint_pub_).toSec() < 1.0) return;
  last_footprint_pub_ = now;
  const double r = config_.local_planner.costmap.robot_radius;
  visualization_msgs::Marker m;
  m.header.stamp = now;
  m.header.frame_id = base_frame_;
  m.ns = "robot_footprint";
  m.frame_locked = true;  // rviz moves it with the robot's tf
  m.action = visualization_msgs::Marker::ADD;
  m.id = 0;  // the disc the costmaps inflate by (robot_radius), 5 cm high
  m.type = visualization_msgs::Marker::CYLINDER;
  m.pose.position.z = 0.025;
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = 2.0 * r;
  m.scale.z = 0.05;
  m.color.r = 0.1f;
  m.color.g = 0.4f;
  m.color.b = 1.0f;
  m.color.a = 0.5f;
  footprint_pub_.publish(m);
  m.id = 1;  // heading: an arrow from the centre to the front edge
  m.type = visualization_msgs::Marker::ARROW;
  m.pose.position.z = 0.06;
  m.scale.x = r;
  m.scale.y = m.scale.z = 0.05;
  m.color.r = 1.0f;
  m.color.g = 0.8f;
  m.color.b = 0.0f;
  m.color.a = 1.0f;
  footprint_pub_.publish(m);
}

void MetricPlannerNodelet::controlStep() {
  takeRequests();
  core::Pose2D robot;
  const bool have_pose = lookup(map_frame_, base_frame_, ros::Time(0), &robot);
  if (have_pose) updateCostmaps(robot);
  const core::Costmap local = have_pose ? local_.costmap() : core::Costmap();
  if (have_pose) publishCostmap(local);
  publishFootprint();
  if (!active_) return;
  if (have_pose) publishFeedback(robot);
  const double now = ros::Time::now().toSec();
  if (!have_pose || last_scan_stamp_.isZero() || now - last_scan_stamp_.toSec() > stale_timeout_) {
    NODELET_WARN_THROTTLE(5.0, "splam_mm/MetricPlanner: %s: stopped", have_pose ? "the scan is stale" : "no robot pose");
    publish(0.0, 0.0);
    return;
  }
  const core::MetricCommand c = controller_.step(local, robot, v_, w_, now);
  if (c.replanned) {
    nav_msgs::Path path;
    path.header.stamp = ros::Time::now();
    path.header.frame_id = map_frame_;
    for (const core::Pose2D& p : controller_.path().poses) {
      geometry_msgs::PoseStamped s;
      s.header = path.header;
      s.pose = toPoseMsg(p);
      path.poses.push_back(s);
    }
    path_pub_.publish(path);
  }
  if (c.state == core::MetricState::kSucceeded || c.state == core::MetricState::kFailed) return finish(c);
  if (c.state != last_state_ && (c.state == core::MetricState::kRotating))
    NODELET_WARN("splam_mm/MetricPlanner: recovery (%s)", c.reason.c_str());
  last_state_ = c.state;
  publish(c.v, c.w);
}

}  // namespace nodelets
}  // namespace splam_mm

PLUGINLIB_EXPORT_CLASS(splam_mm::nodelets::MetricPlannerNodelet, nodelet::Nodelet)
