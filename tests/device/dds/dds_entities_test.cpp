#include "hsc/device/dds/dds_entities.hpp"

#include <gtest/gtest.h>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <string>

#include "hsc/device/dds/participant_factory.hpp"
#include "hsc/device/dds/topic_qos.hpp"
#include "hsc/tests/support/dds_domain.hpp"
#include "hsc/tests/support/dds_test_profile.hpp"

namespace hsc::device {
namespace {

DdsProfile TestProfile() {
  return {test::TestDdsProfile().xml_file, test::TestDdsProfile().participant_profile};
}

TEST(DdsEntities, DeviceTopicsAreTheFiveTopicsOfTheDeviceWithTheirIdlTypes) {
  ParticipantPtr participant = CreateParticipant(TestProfile(), test::UniqueDomainId());
  const DeviceTopics topics = MakeDeviceTopics(*participant, "the test");
  ASSERT_NE(topics.samples, nullptr);
  ASSERT_NE(topics.command, nullptr);
  ASSERT_NE(topics.task_state, nullptr);
  ASSERT_NE(topics.control, nullptr);
  ASSERT_NE(topics.status, nullptr);
  ASSERT_NE(topics.publisher, nullptr);
  ASSERT_NE(topics.subscriber, nullptr);
  EXPECT_EQ(topics.samples->get_name(), kDeviceSamplesTopic);
  EXPECT_EQ(topics.command->get_name(), kFilterCommandTopic);
  EXPECT_EQ(topics.task_state->get_name(), kTaskStateTopic);
  EXPECT_EQ(topics.control->get_name(), kDeviceControlTopic);
  EXPECT_EQ(topics.status->get_name(), kDeviceStatusTopic);
  EXPECT_EQ(topics.samples->get_type_name(), "hsc::device::idl::DeviceSamples");
  EXPECT_EQ(topics.command->get_type_name(), "hsc::device::idl::FilterCommand");
  EXPECT_EQ(topics.task_state->get_type_name(), "hsc::device::idl::TaskState");
  EXPECT_EQ(topics.control->get_type_name(), "hsc::device::idl::DeviceControl");
  EXPECT_EQ(topics.status->get_type_name(), "hsc::device::idl::DeviceStatus");
}

TEST(DdsEntities, ATopicMadeTwiceOnOneParticipantIsRefusedNamingIt) {
  ParticipantPtr participant = CreateParticipant(TestProfile(), test::UniqueDomainId());
  MakeDeviceTopics(*participant, "the test");
  try {
    MakeDeviceTopics(*participant, "the test");
    FAIL() << "the second set of topics was created";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(kDeviceSamplesTopic), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hsc::device
