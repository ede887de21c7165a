#pragma once

// The one place every DDS participant of the product is made (DESIGN §4, the network rule):
// it loads the chosen XML profile and creates the participant from it, so that what the
// participant does on the network is decided by a reviewed file, and one test can check it.
// Internal to device/dds (it exposes Fast DDS types).

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include <memory>
#include <string>

namespace hsc::device {

namespace fdds = eprosima::fastdds::dds;

/// Which XML profile file a participant is made from.
struct DdsProfile {
  std::string xml_file;             ///< Path of a Fast DDS XML profile file.
  std::string participant_profile;  ///< Participant profile in it; empty: the file's default.
};

/// The shipped default, `assets/dds/default-loopback.xml`: loopback only (UDPv4 on 127.0.0.1
/// and shared memory, multicast off, unicast initial peers on 127.0.0.1).
DdsProfile DefaultDdsProfile();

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
