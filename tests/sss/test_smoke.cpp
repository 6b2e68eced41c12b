#include <gtest/gtest.h>
#include "sss/diffusion.h"
TEST(Smoke, Builds) { EXPECT_GT(sss::Dipole(1, 0.1, 1.3).total(), 0); }
