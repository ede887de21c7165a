#pragma once

// Which Fast DDS XML profile a participant is made from (plain: no Fast DDS types), so that
// headers of the app-side link can name a profile without including Fast DDS.

#include <string>

namespace hsc::device {

/// A Fast DDS XML profile file and the participant profile in it.
struct DdsProfile {
  std::string xml_file;             ///< Path of a Fast DDS XML profile file.
  std::string participant_profile;  ///< Participant profile in it; empty: the file's default.
};

/// The shipped default, `assets/dds/default-loopback.xml`: loopback only (UDPv4 on 127.0.0.1, no
/// shared memory, multicast off, unicast initial peers on 127.0.0.1).
DdsProfile DefaultDdsProfile();

/// The timing parts of the QoS (ARCHITECTURE §4): the liveliness lease of every writer (announced
/// at a third of it) and the FilterCommand deadline. The device and the link must use the
/// same lease (a reader cannot ask for a shorter one than the writer offers). Tests under load
/// use longer ones.
struct TopicTiming {
  double liveliness_lease_s = 0.1;
  double filter_command_deadline_s = 0.1;
};

}  // namespace hsc::device
