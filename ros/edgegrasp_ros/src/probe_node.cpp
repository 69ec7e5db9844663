// edgegrasp_ros_probe: the end-to-end test's observer. Subscribes to the camera topic (`image`),
// the node's grasps (`grasps`) and annotated image (`annotated`); exits 0 as soon as a
// GraspArray with at least ~min_grasps grasps (and poses, with ~need_poses) carries the stamp and
// frame_id of an image that was published, and an annotated image with the same stamp arrived
// (with ~need_annotated). Exits 1 after ~timeout seconds. One line on stdout says what it saw.
#include <ros/ros.h>
#include <sensor_msgs/Image.h>

#include <cstdio>
#include <map>
#include <set>
#include <string>

#include "edgegrasp_msgs/GraspArray.h"

namespace {

std::map<ros::Time, std::string> g_images;  // stamp -> frame_id of every image seen
std::set<ros::Time> g_annotated;
std::set<ros::Time> g_matched;  // GraspArrays that matched an image
int g_arrays = 0, g_min_grasps = 1;
bool g_need_poses = true;
std::string g_last;

void on_image(const sensor_msgs::ImageConstPtr& m) {
  g_images[m->header.stamp] = m->header.frame_id;
}

void on_annotated(const sensor_msgs::ImageConstPtr& m) {
  g_annotated.insert(m->header.stamp);
}

void on_grasps(const edgegrasp_msgs::GraspArrayConstPtr& m) {
  ++g_arrays;
  const auto it = g_images.find(m->header.stamp);
  int with_pose = 0;
  for (const auto& g : m->grasps) with_pose += g.has_pose ? 1 : 0;
  char line[512];
  std::snprintf(line, sizeof line,
                "{\"stamp\":\"%u.%09u\",\"frame_id\":\"%s\",\"image_seen\":%s,"
                "\"grasps\":%zu,\"with_pose\":%d,\"selected\":%d,\"scheme\":\"%s\","
                "\"payload_bytes\":%u,\"total_ms\":%.1f}",
                m->header.stamp.sec, m->header.stamp.nsec, m->header.frame_id.c_str(),
                it != g_images.end() ? "true" : "false", m->grasps.size(), with_pose, m->selected,
                m->scheme.c_str(), m->payload_bytes, static_cast<double>(m->total_ms));
  g_last = line;
  std::printf("probe: grasps %s\n", line);
  std::fflush(stdout);
  if (it == g_images.end() || it->second != m->header.frame_id) return;
  if (static_cast<int>(m->grasps.size()) < g_min_grasps) return;
  if (g_need_poses && with_pose == 0 && !m->grasps.empty()) return;
  g_matched.insert(m->header.stamp);
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "edgegrasp_ros_probe");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  double timeout = 60;
  bool need_annotated = true;
  pnh.param("timeout", timeout, 60.0);
  pnh.param("min_grasps", g_min_grasps, 1);
  pnh.param("need_poses", g_need_poses, true);
  pnh.param("need_annotated", need_annotated, true);

  auto images = nh.subscribe("image", 10, on_image);
  auto annotated = nh.subscribe("annotated", 10, on_annotated);
  auto grasps = nh.subscribe("grasps", 10, on_grasps);

  const auto deadline = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && ros::WallTime::now() < deadline) {
    ros::spinOnce();
    for (const auto& stamp : g_matched) {
      if (!need_annotated || g_annotated.count(stamp) != 0) {
        std::printf("probe: OK %s (images %zu, grasp arrays %d, annotated %zu)\n", g_last.c_str(),
                    g_images.size(), g_arrays, g_annotated.size());
        return 0;
      }
    }
    ros::WallDuration(0.02).sleep();
  }
  std::printf(
      "probe: FAILED after %.0f s: images %zu, grasp arrays %d (matching %zu), "
      "annotated %zu; last %s\n",
      timeout, g_images.size(), g_arrays, g_matched.size(), g_annotated.size(), g_last.c_str());
  return 1;
}
