// The LCM URLs every process agrees on.
#include <gtest/gtest.h>

#include <cstdlib>

#include "lcm_url.hpp"

using namespace juggler;

TEST(LcmUrl, DefaultPrivatePortAndReceiveBuffer) {
  EXPECT_EQ(lcm_url::on_port(24000), "udpm://239.255.76.67:24000?ttl=0");
  unsetenv("LCM_DEFAULT_URL");
  EXPECT_EQ(lcm_url::default_url(), "udpm://239.255.76.67:7667?ttl=0");
  setenv("LCM_DEFAULT_URL", "udpm://239.255.76.67:25000?ttl=1", 1);
  EXPECT_EQ(lcm_url::default_url(), "udpm://239.255.76.67:25000?ttl=1");
  EXPECT_EQ(lcm_url::with_receive_buffer("", 1024), "udpm://239.255.76.67:25000?ttl=1&recv_buf_size=1024");
  unsetenv("LCM_DEFAULT_URL");
  EXPECT_EQ(lcm_url::with_receive_buffer("udpm://239.255.76.67:1", 8), "udpm://239.255.76.67:1?recv_buf_size=8");
  EXPECT_EQ(lcm_url::with_receive_buffer("udpm://g:1?recv_buf_size=5", 8), "udpm://g:1?recv_buf_size=5") << "kept";
  EXPECT_EQ(lcm_url::with_receive_buffer("memq://", 8), "memq://") << "not udpm";
}
