// A profile reduced to fewer Gaussians by merging neighbours, so the total reflectance (the sum of
// weights) stays exactly the same and the profile only loses detail in its shape: the viewer's
// "number of Gaussians" control and sss-bench's K axis.
#pragma once

#include "sss/profile.h"

namespace sss {

// Merges, until `count` terms are left, the adjacent pair (terms are sorted by variance) whose
// variances are closest in ratio. The merged term carries the sum of both weights per channel
// and their variances averaged with the channel-mean weights, which keeps sum_k w_k v_k (the
// profile's second moment, i.e. its mean squared radius) for a grey-weighted profile.
// count >= the profile's size returns it unchanged; count < 1 is treated as 1.
DiffusionProfile reduce_gaussians(const DiffusionProfile& profile, int count);

}  // namespace sss
