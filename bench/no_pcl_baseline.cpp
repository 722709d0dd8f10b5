// Built instead of pcl_baseline.cpp when PCL is not available.
#include "baseline.hpp"

namespace mavtrack::bench {

std::unique_ptr<Pipeline> make_pcl_pipeline(const BaselineConfig&) { return nullptr; }

}  // namespace mavtrack::bench
