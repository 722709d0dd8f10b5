// The baseline pipeline with PCL, as the original implementation ran it on every frame: the
// frame's points into a pcl::PointCloud, PassThrough filters (range, then height after
// the sensor-to-world transform: the ground), a KdTreeFLANN over what is left, radiusSearch around the
// predicted position and the centroid of the neighbours.
#include <pcl/common/centroid.h>
#include <pcl/common/transforms.h>
#include <pcl/filters/passthrough.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <limits>

#include "baseline.hpp"

namespace mavtrack::bench {
namespace {

class PclPipeline : public Pipeline {
 public:
  explicit PclPipeline(const BaselineConfig& c)
      : T_(c.sensor_pose.to_world(0.0).cast<float>().matrix()),
        min_range_(static_cast<float>(c.min_range)),
        raw_(new pcl::PointCloud<pcl::PointXYZ>),
        ranged_(new pcl::PointCloud<pcl::PointXYZ>),
        world_(new pcl::PointCloud<pcl::PointXYZ>),
        band_(new pcl::PointCloud<pcl::PointXYZ>) {}

  FrameResult extract(std::span<const Point> frame, const Eigen::Vector3d& centre, double radius, double z_lo,
                      double z_hi) override {
    FrameResult out;
    // The integrated frame as a cloud (the original concatenated its deque of driver messages).
    raw_->clear();
    raw_->reserve(frame.size());
    for (const Point& p : frame) raw_->push_back(pcl::PointXYZ(p.xyz.x(), p.xyz.y(), p.xyz.z()));
    pcl::PassThrough<pcl::PointXYZ> range;
    range.setInputCloud(raw_);
    range.setFilterFieldName("x");
    range.setFilterLimits(min_range_, std::numeric_limits<float>::max());
    range.filter(*ranged_);
    pcl::transformPointCloud(*ranged_, *world_, T_);
    pcl::PassThrough<pcl::PointXYZ> height;
    height.setInputCloud(world_);
    height.setFilterFieldName("z");
    height.setFilterLimits(static_cast<float>(z_lo), static_cast<float>(z_hi));
    height.filter(*band_);
    out.filtered = static_cast<int>(band_->size());
    if (band_->empty()) return out;
    tree_.setInputCloud(band_);
    const pcl::PointXYZ q(static_cast<float>(centre.x()), static_cast<float>(centre.y()),
                          static_cast<float>(centre.z()));
    tree_.radiusSearch(q, radius, indices_, sq_dist_);
    out.neighbours = static_cast<int>(indices_.size());
    if (indices_.empty()) return out;
    Eigen::Vector4f c;
    pcl::compute3DCentroid(*band_, indices_, c);
    out.found = true;
    out.centroid = c.head<3>().cast<double>();
    return out;
  }

 private:
  Eigen::Matrix4f T_;
  float min_range_;
  pcl::PointCloud<pcl::PointXYZ>::Ptr raw_, ranged_, world_, band_;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree_;
  pcl::Indices indices_;
  std::vector<float> sq_dist_;
};

}  // namespace

std::unique_ptr<Pipeline> make_pcl_pipeline(const BaselineConfig& config) {
  return std::make_unique<PclPipeline>(config);
}

}  // namespace mavtrack::bench
