// Small statistics for reports. No LibTorch.
#pragma once

#include <utility>
#include <vector>

namespace graspvs {

// The Wilson score interval of a binomial proportion: `successes` of `n` at normal quantile z
// (1.96: 95 %). Unlike the normal approximation it stays inside [0, 1] and is honest at 0 or n
// successes and for small n, which a per-fold accuracy of a dozen images is. {0, 1} for n = 0.
std::pair<double, double> WilsonInterval(int successes, int n, double z = 1.959963984540054);

// Two classifiers scored on the same items: the exact two-sided McNemar p-value, from the items
// only the first got right (`only_a`) and those only the second did (`only_b`): the probability,
// if either is as likely to win an item they disagree on, of a split at least this uneven,
// min(1, 2 P(X <= min(only_a, only_b))), X ~ Binomial(only_a + only_b, 1/2). 1 when they agree
// on every item.
double McNemarExactP(int only_a, int only_b);

// The middle value (the mean of the two middle ones for an even count); 0 for no values.
double Median(std::vector<double> v);

}  // namespace graspvs
