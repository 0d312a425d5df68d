#include <gtest/gtest.h>
#include "pelco_d.hpp"
TEST(Pelco, Placeholder) { EXPECT_EQ(fieldtrack::drivers::pelco::query_pan(1)[6], 0x52); }
