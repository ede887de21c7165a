#pragma once

// Topic names and the QoS of every app <-> device topic (ARCHITECTURE §4, the DDS table), in one
// place so the device, the app's link and the bare ping-pong benchmark agree. Internal to
// device/dds (Fast DDS types). Writer and reader QoS start from the publisher's/subscriber's
// defaults, i.e. from the loaded XML profile (the test profile turns data sharing off there).

#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "hsc/device/dds/dds_profile.hpp"

namespace hsc::device {

namespace fdds = eprosima::fastdds::dds;

inline constexpr const char* kDeviceSamplesTopic = "hsc_DeviceSamples";
inline constexpr const char* kFilterCommandTopic = "hsc_FilterCommand";
inline constexpr const char* kTaskStateTopic = "hsc_TaskState";
inline constexpr const char* kDeviceControlTopic = "hsc_DeviceControl";
inline constexpr const char* kDeviceStatusTopic = "hsc_DeviceStatus";
inline constexpr const char* kHandleInputTopic = "hsc_HandleInput";
/// The bare ping-pong of hsc check-timing (round_trip_timing): FilterCommand out, DeviceSamples
/// back.
inline constexpr const char* kPingTopic = "hsc_bench_Ping";
inline constexpr const char* kPongTopic = "hsc_bench_Pong";

/// The history depth of the reliable keep-last sample and command topics.
inline constexpr int kKeepLastDepth = 16;

/// DeviceSamples: reliable, keep last kKeepLastDepth, volatile, automatic liveliness.
fdds::DataWriterQos DeviceSamplesWriterQos(const fdds::Publisher& publisher,
                                           const TopicTiming& timing);
fdds::DataReaderQos DeviceSamplesReaderQos(const fdds::Subscriber& subscriber,
                                           const TopicTiming& timing);
/// FilterCommand: reliable, keep last kKeepLastDepth, deadline, automatic liveliness.
fdds::DataWriterQos FilterCommandWriterQos(const fdds::Publisher& publisher,
                                           const TopicTiming& timing);
fdds::DataReaderQos FilterCommandReaderQos(const fdds::Subscriber& subscriber,
                                           const TopicTiming& timing);
/// TaskState, and HandleInput (the person's mouse or gamepad): best effort, keep last 1 (only
/// the newest matters; a lost one is superseded by the next, one display frame later).
fdds::DataWriterQos TaskStateWriterQos(const fdds::Publisher& publisher);
fdds::DataReaderQos TaskStateReaderQos(const fdds::Subscriber& subscriber);
/// DeviceControl: reliable, volatile (a restarted device never sees an old command), keep
/// last kKeepLastDepth.
fdds::DataWriterQos DeviceControlWriterQos(const fdds::Publisher& publisher,
                                           const TopicTiming& timing);
fdds::DataReaderQos DeviceControlReaderQos(const fdds::Subscriber& subscriber,
                                           const TopicTiming& timing);
/// DeviceStatus: reliable, keep last 1, transient local (a link that starts late gets the
/// current status at once), automatic liveliness: the app's "device lost" signal.
fdds::DataWriterQos DeviceStatusWriterQos(const fdds::Publisher& publisher,
                                          const TopicTiming& timing);
fdds::DataReaderQos DeviceStatusReaderQos(const fdds::Subscriber& subscriber,
                                          const TopicTiming& timing);

}  // namespace hsc::device
