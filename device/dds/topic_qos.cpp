#include "hsc/device/dds/topic_qos.hpp"

#include <cmath>

namespace hsc::device {
namespace {

eprosima::fastrtps::Duration_t Seconds(double s) {
  const double whole = std::floor(s);
  return {static_cast<std::int32_t>(whole),
          static_cast<std::uint32_t>(std::lround((s - whole) * 1e9))};
}

template <class Qos>
void Reliable(Qos& qos, int depth) {
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = depth;
  qos.resource_limits().max_samples = depth;
  qos.resource_limits().max_instances = 1;
  qos.resource_limits().max_samples_per_instance = depth;
}

template <class Qos>
void Liveliness(Qos& qos, const TopicTiming& timing) {
  qos.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  qos.liveliness().lease_duration = Seconds(timing.liveliness_lease_s);
  qos.liveliness().announcement_period = Seconds(timing.liveliness_lease_s / 3.0);
}

}  // namespace

fdds::DataWriterQos DeviceSamplesWriterQos(const fdds::Publisher& publisher,
                                           const TopicTiming& timing) {
  fdds::DataWriterQos qos = publisher.get_default_datawriter_qos();
  Reliable(qos, kKeepLastDepth);
  Liveliness(qos, timing);
  return qos;
}

fdds::DataReaderQos DeviceSamplesReaderQos(const fdds::Subscriber& subscriber,
                                           const TopicTiming& timing) {
  fdds::DataReaderQos qos = subscriber.get_default_datareader_qos();
  Reliable(qos, kKeepLastDepth);
  Liveliness(qos, timing);
  return qos;
}

fdds::DataWriterQos FilterCommandWriterQos(const fdds::Publisher& publisher,
                                           const TopicTiming& timing) {
  fdds::DataWriterQos qos = publisher.get_default_datawriter_qos();
  Reliable(qos, kKeepLastDepth);
  Liveliness(qos, timing);
  qos.deadline().period = Seconds(timing.filter_command_deadline_s);
  return qos;
}

fdds::DataReaderQos FilterCommandReaderQos(const fdds::Subscriber& subscriber,
                                           const TopicTiming& timing) {
  fdds::DataReaderQos qos = subscriber.get_default_datareader_qos();
  Reliable(qos, kKeepLastDepth);
  Liveliness(qos, timing);
  qos.deadline().period = Seconds(timing.filter_command_deadline_s);
  return qos;
}

fdds::DataWriterQos TaskStateWriterQos(const fdds::Publisher& publisher) {
  fdds::DataWriterQos qos = publisher.get_default_datawriter_qos();
  qos.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 1;
  return qos;
}

fdds::DataReaderQos TaskStateReaderQos(const fdds::Subscriber& subscriber) {
  fdds::DataReaderQos qos = subscriber.get_default_datareader_qos();
  qos.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 1;
  return qos;
}

fdds::DataWriterQos DeviceControlWriterQos(const fdds::Publisher& publisher,
                                           const TopicTiming& timing) {
  fdds::DataWriterQos qos = publisher.get_default_datawriter_qos();
  Reliable(qos, kKeepLastDepth);
  Liveliness(qos, timing);
  return qos;
}

fdds::DataReaderQos DeviceControlReaderQos(const fdds::Subscriber& subscriber,
                                           const TopicTiming& timing) {
  fdds::DataReaderQos qos = subscriber.get_default_datareader_qos();
  Reliable(qos, kKeepLastDepth);
  Liveliness(qos, timing);
  return qos;
}

fdds::DataWriterQos DeviceStatusWriterQos(const fdds::Publisher& publisher,
                                          const TopicTiming& timing) {
  fdds::DataWriterQos qos = publisher.get_default_datawriter_qos();
  Reliable(qos, 1);
  qos.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  Liveliness(qos, timing);
  return qos;
}

fdds::DataReaderQos DeviceStatusReaderQos(const fdds::Subscriber& subscriber,
                                          const TopicTiming& timing) {
  fdds::DataReaderQos qos = subscriber.get_default_datareader_qos();
  Reliable(qos, 1);
  qos.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  Liveliness(qos, timing);
  return qos;
}

}  // namespace hsc::device
