#pragma once

// The one place every DDS participant of the product is made (ARCHITECTURE §4, the network rule):
// it loads the chosen XML profile and creates the participant from it, so that what the
// participant does on the network is decided by a reviewed file, and one test can check it.
// Internal to device/dds (it exposes Fast DDS types).

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include <memory>
#include <string>

#include "hsc/device/dds/dds_profile.hpp"

namespace hsc::device {

namespace fdds = eprosima::fastdds::dds;

/// Deletes the participant's entities and the participant.
struct ParticipantDeleter {
  void operator()(fdds::DomainParticipant* participant) const;
};
using ParticipantPtr = std::unique_ptr<fdds::DomainParticipant, ParticipantDeleter>;

/// Loads `profile.xml_file` (once per process and file) and creates a participant in
/// `domain_id` from its participant profile. Writers and readers then made with the default
/// QoS of their publisher/subscriber start from the file's default writer/reader profiles.
/// @throws std::invalid_argument if `domain_id` is outside [0, 232].
/// @throws std::runtime_error naming the file (and profile) if Fast DDS refuses either.
ParticipantPtr CreateParticipant(const DdsProfile& profile, int domain_id,
                                 fdds::DomainParticipantListener* listener = nullptr,
                                 const fdds::StatusMask& mask = fdds::StatusMask::none());

}  // namespace hsc::device
