#pragma once

// Small helpers to make the topics, writers and readers of a participant. Internal to
// device/dds. Everything made here is deleted with the participant (ParticipantDeleter).

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <string>

namespace hsc::device {

namespace fdds = eprosima::fastdds::dds;

/// The five topics of the device (ARCHITECTURE §4, "DDS") on one participant, with the
/// publisher and subscriber their writers and readers are made from.
struct DeviceTopics {
  fdds::Topic* samples = nullptr;       ///< hsc_DeviceSamples (device → app)
  fdds::Topic* command = nullptr;       ///< hsc_FilterCommand (app → device)
  fdds::Topic* task_state = nullptr;    ///< hsc_TaskState (app → device)
  fdds::Topic* control = nullptr;       ///< hsc_DeviceControl (app → device)
  fdds::Topic* status = nullptr;        ///< hsc_DeviceStatus (device → app)
  fdds::Topic* handle_input = nullptr;  ///< hsc_HandleInput (app → device)
  fdds::Publisher* publisher = nullptr;
  fdds::Subscriber* subscriber = nullptr;
};

/// Registers the device's IDL types and creates its five topics, a publisher and a subscriber
/// (default QoS of the participant's profile) on `participant`. `side` names who asks ("the
/// device", "the device link") in the error.
/// @throws std::runtime_error naming the topic, or `side` for the publisher or subscriber.
DeviceTopics MakeDeviceTopics(fdds::DomainParticipant& participant, const std::string& side);

/// Registers `type` (once) and creates the topic `name` of it.
/// @throws std::runtime_error naming the topic if Fast DDS refuses.
fdds::Topic* MakeTopic(fdds::DomainParticipant& participant, fdds::TypeSupport type,
                       const std::string& name);

/// @throws std::runtime_error naming the topic if Fast DDS refuses the QoS.
fdds::DataWriter* MakeWriter(fdds::Publisher& publisher, fdds::Topic& topic,
                             const fdds::DataWriterQos& qos,
                             fdds::DataWriterListener* listener = nullptr,
                             const fdds::StatusMask& mask = fdds::StatusMask::none());

/// @throws std::runtime_error naming the topic if Fast DDS refuses the QoS.
fdds::DataReader* MakeReader(fdds::Subscriber& subscriber, fdds::Topic& topic,
                             const fdds::DataReaderQos& qos,
                             fdds::DataReaderListener* listener = nullptr,
                             const fdds::StatusMask& mask = fdds::StatusMask::none());

}  // namespace hsc::device
