#include "hsc/device/dds/participant_factory.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <mutex>
#include <set>
#include <stdexcept>

namespace hsc::device {
namespace {

using eprosima::fastrtps::types::ReturnCode_t;

// The largest domain id for which Fast DDS's well-known ports (7400 + 250·id + …) stay valid.
constexpr int kMaxDomainId = 232;

void LoadOnce(const std::string& xml_file) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  const std::lock_guard lock(mutex);
  if (loaded.count(xml_file) != 0) return;
  if (fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(xml_file) !=
      ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("DDS profile file '" + xml_file +
                             "': Fast DDS could not load it (expected a readable Fast DDS XML "
                             "profile file)");
  }
  loaded.insert(xml_file);
}

}  // namespace

DdsProfile DefaultDdsProfile() {
  return {HSC_DEFAULT_DDS_PROFILE, "hsc_loopback"};
}

void ParticipantDeleter::operator()(fdds::DomainParticipant* participant) const {
  if (participant == nullptr) return;
  participant->set_listener(nullptr);
  participant->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
}

ParticipantPtr CreateParticipant(const DdsProfile& profile, int domain_id,
                                 fdds::DomainParticipantListener* listener,
                                 const fdds::StatusMask& mask) {
  if (domain_id < 0 || domain_id > kMaxDomainId) {
    throw std::invalid_argument("DDS domain id " + std::to_string(domain_id) + ": expected 0 to " +
                                std::to_string(kMaxDomainId));
  }
  LoadOnce(profile.xml_file);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* participant = nullptr;
  if (profile.participant_profile.empty()) {
    participant =
        factory->create_participant(static_cast<fdds::DomainId_t>(domain_id),
                                    factory->get_default_participant_qos(), listener, mask);
  } else {
    fdds::DomainParticipantQos qos;
    if (factory->get_participant_qos_from_profile(profile.participant_profile, qos) !=
        ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("DDS profile file '" + profile.xml_file +
                               "': no participant profile named '" + profile.participant_profile +
                               "'");
    }
    participant =
        factory->create_participant(static_cast<fdds::DomainId_t>(domain_id), qos, listener, mask);
  }
  if (participant == nullptr) {
    throw std::runtime_error("DDS profile file '" + profile.xml_file +
                             "': Fast DDS could not create a participant in domain " +
                             std::to_string(domain_id) + " from it");
  }
  return ParticipantPtr(participant);
}

}  // namespace hsc::device
