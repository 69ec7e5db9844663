// edgegrasp_camera: a camera topic without hardware. Plays a folder of PPM/PGM images (or one
// file) through hal::sim::FileCamera, or the synthetic table-top scenes through
// hal::sim::SceneCamera (ros_core::ImageSource), as sensor_msgs/Image (rgb8) on `image_raw`,
// stamped with ros::Time::now() at capture. Parameters (private):
//   ~source     "synthetic" (default) or a path (folder of .ppm/.pgm, played in name order)
//   ~rate       frames per second (default 2)
//   ~frames     stop after this many (0 = until shut down, or the end of a non-looping folder)
//   ~loop       folder: start again after the last image (default true)
//   ~frame_id   header.frame_id (default "camera")
//   ~width, ~height, ~seed, ~objects   synthetic: image size, scene seed of frame 0, "A-B"
//   ~wait_for_subscribers  publish only once this many subscribers are connected (default 0)
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>

#include <memory>
#include <string>

#include "edgegrasp/ros_core/image_source.hpp"

namespace core = edgegrasp::ros_core;

int main(int argc, char** argv) {
  ros::init(argc, argv, "edgegrasp_camera");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  std::string source, frame_id, objects;
  double rate = 2.0;
  int frames = 0, width = 320, height = 240, seed = 4242, wait_for = 0;
  bool loop = true;
  pnh.param<std::string>("source", source, "synthetic");
  pnh.param<std::string>("frame_id", frame_id, "camera");
  pnh.param<std::string>("objects", objects, "1-3");
  pnh.param("rate", rate, 2.0);
  pnh.param("frames", frames, 0);
  pnh.param("loop", loop, true);
  pnh.param("width", width, 320);
  pnh.param("height", height, 240);
  pnh.param("seed", seed, 4242);
  pnh.param("wait_for_subscribers", wait_for, 0);

  core::ImageSourceConfig ic;
  ic.source = source;
  ic.loop = loop;
  ic.width = width;
  ic.height = height;
  ic.seed = static_cast<std::uint64_t>(seed);
  ic.objects = objects;
  std::string error;
  auto camera = core::ImageSource::open(ic, error);
  if (!camera) {
    ROS_FATAL("edgegrasp_camera: %s: %s", source.c_str(), error.c_str());
    return 1;
  }
  auto pub = nh.advertise<sensor_msgs::Image>("image_raw", 2);
  ROS_INFO("edgegrasp_camera: %s, %dx%d at %.1f Hz on %s", source.c_str(), camera->width(),
           camera->height(), rate, pub.getTopic().c_str());

  ros::Rate r(rate > 0 ? rate : 2.0);
  int sent = 0;
  while (ros::ok() && (frames == 0 || sent < frames)) {
    if (static_cast<int>(pub.getNumSubscribers()) < wait_for) {
      ros::Duration(0.05).sleep();
      continue;
    }
    sensor_msgs::Image msg;
    std::uint64_t sequence = 0;
    const auto result = camera->next(msg.data, sequence);
    if (result == core::ImageResult::kEnd) break;
    if (result != core::ImageResult::kOk) {
      ROS_WARN_THROTTLE(5.0, "edgegrasp_camera: capture failed (%d)", static_cast<int>(result));
      if (result == core::ImageResult::kFailed) return 2;
      r.sleep();
      continue;
    }
    msg.encoding = sensor_msgs::image_encodings::RGB8;
    msg.width = static_cast<std::uint32_t>(camera->width());
    msg.height = static_cast<std::uint32_t>(camera->height());
    msg.step = msg.width * 3U;
    msg.header.stamp = ros::Time::now();
    msg.header.frame_id = frame_id;
    msg.header.seq = static_cast<std::uint32_t>(sequence);
    pub.publish(msg);
    ++sent;
    ros::spinOnce();
    r.sleep();
  }
  ROS_INFO("edgegrasp_camera: %d frames published", sent);
  return 0;
}
