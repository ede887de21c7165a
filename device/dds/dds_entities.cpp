#include "hsc/device/dds/dds_entities.hpp"

#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <stdexcept>

#include "device_topicsPubSubTypes.h"
#include "hsc/device/dds/topic_qos.hpp"

namespace hsc::device {

using eprosima::fastrtps::types::ReturnCode_t;

DeviceTopics MakeDeviceTopics(fdds::DomainParticipant& p, const std::string& side) {
  DeviceTopics t;
  t.samples =
      MakeTopic(p, fdds::TypeSupport(new idl::DeviceSamplesPubSubType()), kDeviceSamplesTopic);
  t.command =
      MakeTopic(p, fdds::TypeSupport(new idl::FilterCommandPubSubType()), kFilterCommandTopic);
  t.task_state = MakeTopic(p, fdds::TypeSupport(new idl::TaskStatePubSubType()), kTaskStateTopic);
  t.control =
      MakeTopic(p, fdds::TypeSupport(new idl::DeviceControlPubSubType()), kDeviceControlTopic);
  t.status = MakeTopic(p, fdds::TypeSupport(new idl::DeviceStatusPubSubType()), kDeviceStatusTopic);
  t.handle_input =
      MakeTopic(p, fdds::TypeSupport(new idl::HandleInputPubSubType()), kHandleInputTopic);
  t.publisher = p.create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  t.subscriber = p.create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (t.publisher == nullptr || t.subscriber == nullptr) {
    throw std::runtime_error("DDS publisher or subscriber of " + side + " not created");
  }
  return t;
}

fdds::Topic* MakeTopic(fdds::DomainParticipant& participant, fdds::TypeSupport type,
                       const std::string& name) {
  const std::string type_name = type.get_type_name();
  if (participant.find_type(type_name).empty() &&
      type.register_type(&participant) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("DDS type '" + type_name + "' of topic '" + name +
                             "' could not be registered");
  }
  fdds::Topic* topic = participant.create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw std::runtime_error("DDS topic '" + name + "' could not be created");
  return topic;
}

fdds::DataWriter* MakeWriter(fdds::Publisher& publisher, fdds::Topic& topic,
                             const fdds::DataWriterQos& qos, fdds::DataWriterListener* listener,
                             const fdds::StatusMask& mask) {
  fdds::DataWriter* writer = publisher.create_datawriter(&topic, qos, listener, mask);
  if (writer == nullptr) {
    throw std::runtime_error("DDS writer of topic '" + topic.get_name() +
                             "' could not be created (QoS refused)");
  }
  return writer;
}

fdds::DataReader* MakeReader(fdds::Subscriber& subscriber, fdds::Topic& topic,
                             const fdds::DataReaderQos& qos, fdds::DataReaderListener* listener,
                             const fdds::StatusMask& mask) {
  fdds::DataReader* reader = subscriber.create_datareader(&topic, qos, listener, mask);
  if (reader == nullptr) {
    throw std::runtime_error("DDS reader of topic '" + topic.get_name() +
                             "' could not be created (QoS refused)");
  }
  return reader;
}

}  // namespace hsc::device
