// Implementation in progress (engineer "common").
#include <pcl/dss/common/anchors.h>
