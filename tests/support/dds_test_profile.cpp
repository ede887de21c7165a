#include "hsc/tests/support/dds_test_profile.hpp"

namespace hsc::test {

const DdsTestProfile& TestDdsProfile() {
  static const DdsTestProfile profile{HSC_SOURCE_DIR "/assets/dds/test-udp-loopback.xml",
                                      "hsc_test_udp_loopback"};
  return profile;
}

}  // namespace hsc::test
