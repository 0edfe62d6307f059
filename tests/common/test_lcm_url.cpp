// The LCM URLs every process agrees on.
#include <gtest/gtest.h>

#include <cstdlib>

#include "daemon/common/lcm_url.hpp"

using namespace juggler;

TEST(LcmUrl, DefaultPrivatePortAndReceiveBuffer) {
  EXPECT_EQ(lcm_url::on_port(24000), "udpm://239.255.76.67:24000?ttl=0");
  unsetenv("LCM_DEFAULT_URL");
  EXPECT_EQ(lcm_url::default_url(), "udpm://239.255.76.67:7667?ttl=0");
  setenv("LCM_DEFAULT_URL", "udpm://239.255.76.67:25000?ttl=1", 1);
  EXPECT_EQ(lcm_url::default_url(), "udpm://239.255.76.67:25000?ttl=1");
  EXPECT_EQ(lcm_url::with_receive_buffer("", 1024), "udpm://239.255.76.67:25000?ttl=1&recv_buf_size=1024");
  unsetenv("LCM_DEFAULT_URL");
  EXPECT_EQ(lcm_url::with_receive_buffer("udpm://239.255.76.67:1", 8),
            "udpm://239.255.76.67:1?recv_buf_size=8");
  EXPECT_EQ(lcm_url::with_receive_buffer("udpm://g:1?recv_buf_size=5", 8), "udpm://g:1?recv_buf_size=5")
      << "kept";
  EXPECT_EQ(lcm_url::with_receive_buffer("memq://", 8), "memq://") << "not udpm";
}

TEST(LcmUrl, TheLabBusIsTheNextPortOnTheSameGroupWithTheSameOptions) {
  EXPECT_EQ(lcm_url::lab_beside("udpm://239.255.76.67:24000?ttl=0"), "udpm://239.255.76.67:24001?ttl=0");
  EXPECT_EQ(lcm_url::lab_beside("udpm://239.255.77.1:7667?ttl=1&recv_buf_size=9"),
            "udpm://239.255.77.1:7668?ttl=1&recv_buf_size=9");
  EXPECT_EQ(lcm_url::lab_beside("udpm://239.255.76.67:30000"), "udpm://239.255.76.67:30001");
  EXPECT_EQ(lcm_url::lab_beside("udpm://239.255.76.67"), "udpm://239.255.76.67:7668") << "LCM's default port";
  EXPECT_EQ(lcm_url::lab_beside("memq://"), "memq://") << "one bus for both";
  EXPECT_EQ(lcm_url::udpm_port("udpm://239.255.76.67:24000?ttl=0"), 24000);
  EXPECT_EQ(lcm_url::port_beside("udpm://239.255.76.67:65535", 1), "udpm://239.255.76.67:65535")
      << "no port 65536";
  EXPECT_EQ(lcm_url::udpm_port("memq://"), -1);
  EXPECT_EQ(lcm_url::udpm_port("udpm://g:x"), -1);
}

TEST(LcmUrl, TheCameraPortIsTwoUpOnTheSameGroupWithTheSameOptions) {
  EXPECT_EQ(lcm_url::cameras_beside("udpm://239.255.76.67:24000?ttl=0&recv_buf_size=9"),
            "udpm://239.255.76.67:24002?ttl=0&recv_buf_size=9");
  EXPECT_EQ(lcm_url::cameras_beside("udpm://239.255.76.67"), "udpm://239.255.76.67:7669")
      << "LCM's default port";
  EXPECT_EQ(lcm_url::cameras_beside("memq://"), "memq://") << "one bus for all";
}
