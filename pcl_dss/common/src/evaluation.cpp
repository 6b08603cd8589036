// Implementation in progress (engineer "common").
#include <pcl/dss/common/evaluation.h>
