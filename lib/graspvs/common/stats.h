// Small statistics for reports. No LibTorch.
#pragma once

#include <utility>
#include <vector>

namespace graspvs {

// The Wilson score interval of a binomial proportion: `successes` of `n` at normal quantile z
// (1.96: 95 %). Unlike the normal approximation it stays inside [0, 1] and is honest at 0 or n
// successes and for small n, which a per-fold accuracy of a dozen images is. {0, 1} for n = 0.
std::pair<double, double> WilsonInterval(int successes, int n, double z = 1.959963984540054);

// The middle value (the mean of the two middle ones for an even count); 0 for no values.
double Median(std::vector<double> v);

}  // namespace graspvs
