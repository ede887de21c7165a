#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <mutex>
#include <stdexcept>

#include "hsc/tests/support/dds_test_profile.hpp"

namespace hsc::test {

void LoadTestDdsProfile() {
  static std::once_flag once;
  std::call_once(once, [] {
    using eprosima::fastrtps::types::ReturnCode_t;
    auto* factory = eprosima::fastdds::dds::DomainParticipantFactory::get_instance();
    const std::string& file = TestDdsProfile().xml_file;
    if (factory->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("Fast DDS could not load the test profile '" + file + "'");
    }
  });
}

}  // namespace hsc::test
