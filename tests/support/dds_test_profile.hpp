#pragma once

#include <string>

namespace hsc::test {

/// The DDS profile every test uses: `assets/dds/test-udp-loopback.xml`.
/// UDP on 127.0.0.1 only, shared memory and data sharing off, multicast off.
struct DdsTestProfile {
  std::string xml_file;             ///< absolute path of the XML file
  std::string participant_profile;  ///< participant profile name inside it
};

/// The test profile of this source tree.
const DdsTestProfile& TestDdsProfile();

/// Loads the test profile into this process's Fast DDS participant factory, once; afterwards
/// its participant, writer and reader profiles are the process defaults.
/// (Defined in hsc_test_support_dds, which links Fast DDS.)
/// @throws std::runtime_error naming the file if Fast DDS rejects it.
void LoadTestDdsProfile();

}  // namespace hsc::test
