// edgegrasp_edge: the ROS 1 node of the edge. A thin layer over edgegrasp::ros_core::EdgeClient
// (the edge application's FrameEncoder and link::RobotLink): sensor_msgs/Image on `image` ->
// encoded (latent, jpeg or raw) -> the server over TLS 1.3 -> grasps, published as
//   ~grasps     edgegrasp_msgs/GraspArray  (header = the image's stamp and frame_id)
//   ~markers    visualization_msgs/MarkerArray (base frame; needs ~calibration)
//   ~annotated  sensor_msgs/Image, the image with the grasps drawn (red jaws, blue plates; the
//               selected one thick)
// Parameters (private): see ros/README.md. Gripper execution is not part of the node.
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>
#include <visualization_msgs/MarkerArray.h>

#include <cv_bridge/cv_bridge.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>

#include "edgegrasp/ros_core/edge_client.hpp"
#include "edgegrasp_msgs/GraspArray.h"

namespace core = edgegrasp::ros_core;

namespace {

template <class T>
T param(const ros::NodeHandle& nh, const std::string& name, T fallback) {
  T value = fallback;
  nh.param(name, value, fallback);
  return value;
}

class EdgeNode {
 public:
  explicit EdgeNode(ros::NodeHandle& nh, ros::NodeHandle& pnh) {
    core::EdgeClientConfig c;
    c.host = param<std::string>(pnh, "host", c.host);
    c.port = static_cast<std::uint16_t>(param<int>(pnh, "port", c.port));
    c.server_name = param<std::string>(pnh, "server_name", c.server_name);
    c.insecure = param<bool>(pnh, "insecure", false);
    c.ca = param<std::string>(pnh, "ca", "");
    c.cert = param<std::string>(pnh, "cert", "");
    c.key = param<std::string>(pnh, "key", "");
    c.device = param<std::string>(pnh, "device", c.device);
    c.models = param<std::string>(pnh, "models", c.models);
    c.point = param<int>(pnh, "point", c.point);
    c.scheme = param<std::string>(pnh, "scheme", c.scheme);
    c.jpeg_quality = param<int>(pnh, "jpeg_quality", c.jpeg_quality);
    c.threads = static_cast<std::uint32_t>(std::max(1, param<int>(pnh, "threads", 1)));
    c.calibration = param<std::string>(pnh, "calibration", "");
    c.grasp_height_mm = param<double>(pnh, "grasp_height_mm", c.grasp_height_mm);
    c.min_score = param<double>(pnh, "min_score", c.min_score);
    c.min_opening_mm = param<double>(pnh, "min_opening_mm", c.min_opening_mm);
    c.max_opening_mm = param<double>(pnh, "max_opening_mm", c.max_opening_mm);
    c.max_age_ms = param<int>(pnh, "max_age_ms", c.max_age_ms);
    c.answer_timeout_ms = param<int>(pnh, "answer_timeout_ms", c.answer_timeout_ms);
    c.max_in_flight = static_cast<std::size_t>(std::max(1, param<int>(pnh, "max_in_flight", 2)));
    base_frame_ = param<std::string>(pnh, "base_frame", "base_link");
    std::string error;
    client_ = core::EdgeClient::create(c, error);
    if (!client_) throw std::runtime_error(error);

    grasps_ = pnh.advertise<edgegrasp_msgs::GraspArray>("grasps", 5);
    markers_ = pnh.advertise<visualization_msgs::MarkerArray>("markers", 5);
    annotated_ = pnh.advertise<sensor_msgs::Image>("annotated", 2);
    image_ = nh.subscribe("image", 1, &EdgeNode::on_image, this);
    ROS_INFO("edgegrasp_edge: scheme %s, server %s:%d, calibration %s, images on %s",
             client_->scheme_name().c_str(), c.host.c_str(), static_cast<int>(c.port),
             client_->has_calibration() ? "yes" : "none", image_.getTopic().c_str());
  }

  void spin() {
    bool was_connected = false;
    while (ros::ok()) {
      ros::spinOnce();
      client_->poll(5, [this](const core::FrameResult& r) { on_result(r); });
      if (client_->connected() != was_connected) {
        was_connected = !was_connected;
        ROS_INFO("edgegrasp_edge: %s the server", was_connected ? "connected to" : "lost");
      }
    }
    client_->close(500);
    ROS_INFO("edgegrasp_edge: %llu images, %llu sent, %llu answered, %llu skipped",
             static_cast<unsigned long long>(received_), static_cast<unsigned long long>(sent_),
             static_cast<unsigned long long>(answered_),
             static_cast<unsigned long long>(received_ - sent_));
  }

 private:
  struct Pending {
    std_msgs::Header header;
    cv_bridge::CvImageConstPtr rgb;
  };

  void on_image(const sensor_msgs::ImageConstPtr& msg) {
    ++received_;
    cv_bridge::CvImageConstPtr rgb;
    try {
      rgb = cv_bridge::toCvShare(msg, sensor_msgs::image_encodings::RGB8);
    } catch (const cv_bridge::Exception& e) {
      ROS_WARN_THROTTLE(5.0, "edgegrasp_edge: image encoding %s: %s", msg->encoding.c_str(),
                        e.what());
      return;
    }
    cv::Mat packed = rgb->image;
    if (!packed.isContinuous()) packed = packed.clone();
    const auto bytes = packed.total() * packed.elemSize();
    std::string error;
    const auto token = ++next_token_;
    const auto status = client_->submit(packed.data, bytes, packed.cols, packed.rows, token, error);
    switch (status) {
      case core::SubmitStatus::kSent:
        ++sent_;
        pending_[token] = Pending{msg->header, rgb};
        break;
      case core::SubmitStatus::kNotConnected:
        ROS_WARN_THROTTLE(5.0, "edgegrasp_edge: not connected to the server; image skipped");
        break;
      case core::SubmitStatus::kBusy:
        break;  // answers outstanding: the newest images win, this one is skipped
      case core::SubmitStatus::kEncodeError:
        ROS_ERROR_THROTTLE(5.0, "edgegrasp_edge: encode: %s", error.c_str());
        break;
    }
  }

  void on_result(const core::FrameResult& r) {
    const auto it = pending_.find(r.token);
    if (it == pending_.end()) return;
    const Pending p = std::move(it->second);
    pending_.erase(it);
    if (r.outcome != core::Outcome::kAnswered) {
      ROS_WARN("edgegrasp_edge: frame %s after %.0f ms", core::to_string(r.outcome), r.total_ms);
      return;
    }
    ++answered_;
    edgegrasp_msgs::GraspArray out;
    out.header = p.header;
    out.base_frame = base_frame_;
    out.scheme = r.scheme;
    out.payload_bytes = static_cast<std::uint32_t>(r.payload_bytes);
    out.encode_ms = static_cast<float>(r.encode_ms);
    out.queue_ms = static_cast<float>(r.queue_ms);
    out.decode_ms = static_cast<float>(r.decode_ms);
    out.detect_ms = static_cast<float>(r.detect_ms);
    out.total_ms = static_cast<float>(r.total_ms);
    out.selected = r.selected;
    out.refusal = r.refusal;
    for (std::size_t i = 0; i < r.grasps.size(); ++i) {
      const auto& g = r.grasps[i];
      edgegrasp_msgs::Grasp m;
      m.cx = g.cx;
      m.cy = g.cy;
      m.width = g.width;
      m.height = g.height;
      m.angle = g.angle;
      m.score = g.score;
      m.object_id = g.object_id;
      for (std::size_t k = 0; k < 4; ++k) m.object_box[k] = g.object_box[k];
      if (const auto& pose = r.poses[i]) {
        m.has_pose = true;
        m.pose.position.x = pose->position_mm[0] / 1000.0;
        m.pose.position.y = pose->position_mm[1] / 1000.0;
        m.pose.position.z = pose->position_mm[2] / 1000.0;
        m.pose.orientation.x = pose->orientation_xyzw[0];
        m.pose.orientation.y = pose->orientation_xyzw[1];
        m.pose.orientation.z = pose->orientation_xyzw[2];
        m.pose.orientation.w = pose->orientation_xyzw[3];
        m.opening_mm = pose->opening_mm;
        m.plate_mm = pose->plate_mm;
        m.yaw_rad = pose->yaw_rad;
        m.height_above_table_mm = pose->height_above_table_mm;
      }
      out.grasps.push_back(m);
    }
    grasps_.publish(out);
    if (markers_.getNumSubscribers() > 0) publish_markers(r, p.header);
    if (annotated_.getNumSubscribers() > 0) publish_annotated(r, p);
  }

  void publish_markers(const core::FrameResult& r, const std_msgs::Header& image_header) {
    visualization_msgs::MarkerArray arr;
    visualization_msgs::Marker clear;
    clear.header.frame_id = base_frame_;
    clear.header.stamp = image_header.stamp;
    clear.action = visualization_msgs::Marker::DELETEALL;
    arr.markers.push_back(clear);
    for (std::size_t i = 0; i < r.poses.size(); ++i) {
      const auto& pose = r.poses[i];
      if (!pose) continue;
      const bool chosen = r.selected >= 0 && static_cast<std::size_t>(r.selected) == i;
      visualization_msgs::Marker m;
      m.header = clear.header;
      m.ns = "grasps";
      m.id = static_cast<int>(i);
      m.type = visualization_msgs::Marker::LINE_LIST;
      m.action = visualization_msgs::Marker::ADD;
      m.pose.orientation.w = 1.0;
      m.scale.x = chosen ? 0.004 : 0.0015;
      m.color.a = 1.0f;
      m.lifetime = ros::Duration(0);
      // The rectangle in the jaw plane: jaws (red) across the closing axis at +/- opening/2,
      // plates (blue) along it.
      using V = std::array<double, 3>;
      const auto at = [&](double sx, double sy) {
        V v{};
        for (std::size_t k = 0; k < 3; ++k) {
          v[k] = (pose->position_mm[k] + sx * pose->closing_axis[k] * pose->opening_mm / 2 +
                  sy * pose->plate_axis[k] * pose->plate_mm / 2) /
                 1000.0;
        }
        return v;
      };
      const V corners[4] = {at(-1, -1), at(-1, 1), at(1, 1), at(1, -1)};
      const auto add = [&m](const V& a, const V& b, float red, float blue) {
        for (const V* p : {&a, &b}) {
          geometry_msgs::Point pt;
          pt.x = (*p)[0];
          pt.y = (*p)[1];
          pt.z = (*p)[2];
          m.points.push_back(pt);
          std_msgs::ColorRGBA col;
          col.r = red;
          col.b = blue;
          col.a = 1.0f;
          m.colors.push_back(col);
        }
      };
      add(corners[0], corners[1], 1.0f, 0.0f);  // jaw
      add(corners[2], corners[3], 1.0f, 0.0f);  // jaw
      add(corners[1], corners[2], 0.0f, 1.0f);  // plate
      add(corners[3], corners[0], 0.0f, 1.0f);  // plate
      arr.markers.push_back(m);
    }
    markers_.publish(arr);
  }

  void publish_annotated(const core::FrameResult& r, const Pending& p) {
    cv_bridge::CvImage out(p.header, sensor_msgs::image_encodings::RGB8, p.rgb->image.clone());
    for (std::size_t i = r.grasps.size(); i-- > 0;) {  // best last, on top
      const auto& g = r.grasps[i];
      const bool chosen = r.selected >= 0 && static_cast<std::size_t>(r.selected) == i;
      const double ca = std::cos(static_cast<double>(g.angle));
      const double sa = std::sin(static_cast<double>(g.angle));
      const double hw = static_cast<double>(g.width) / 2, hh = static_cast<double>(g.height) / 2;
      const auto pt = [&](double u, double v) {
        return cv::Point2d(static_cast<double>(g.cx) + u * ca - v * sa,
                           static_cast<double>(g.cy) + u * sa + v * ca);
      };
      const cv::Point2d k[4] = {pt(-hw, -hh), pt(-hw, hh), pt(hw, hh), pt(hw, -hh)};
      const int t = chosen ? 2 : 1;
      const cv::Scalar red(255, 0, 0), blue(0, 0, 255);  // RGB
      cv::line(out.image, k[0], k[1], red, t, cv::LINE_AA);
      cv::line(out.image, k[2], k[3], red, t, cv::LINE_AA);
      cv::line(out.image, k[1], k[2], blue, t, cv::LINE_AA);
      cv::line(out.image, k[3], k[0], blue, t, cv::LINE_AA);
    }
    annotated_.publish(out.toImageMsg());
  }

  std::unique_ptr<core::EdgeClient> client_;
  std::string base_frame_;
  ros::Publisher grasps_, markers_, annotated_;
  ros::Subscriber image_;
  std::map<std::uint64_t, Pending> pending_;
  std::uint64_t next_token_ = 0, received_ = 0, sent_ = 0, answered_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "edgegrasp_edge");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  try {
    EdgeNode node(nh, pnh);
    node.spin();
  } catch (const std::exception& e) {
    ROS_FATAL("edgegrasp_edge: %s", e.what());
    return 1;
  }
  return 0;
}
