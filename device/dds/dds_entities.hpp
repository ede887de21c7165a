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
