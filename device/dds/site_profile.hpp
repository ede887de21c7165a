#pragma once

// A site host's folder (README.md, "Deploying at a site"): what `hsc site init` and `hsc site
// add-host` write for one PC of a clinic's network (its identity, the site's signed documents,
// its addresses), and the DDS Security profile `nact3d-device --site DIR` and `hsc … --site DIR`
// make from it. Plain types only: the app names a site without including Fast DDS.

#include <string>
#include <vector>

#include "hsc/device/dds/dds_profile.hpp"

namespace hsc::device {

/// What a host of the site may do on the DDS domain (its grant in the permissions document).
enum class SiteRole {
  kStation,   ///< the operator PC: writes DeviceControl, FilterCommand, TaskState, HandleInput
  kRobot,     ///< the robot PC: writes DeviceSamples and DeviceStatus
  kObserver,  ///< reads DeviceSamples and DeviceStatus, writes nothing
};

/// "station", "robot" or "observer".
const char* ToString(SiteRole role);
/// @throws std::invalid_argument naming `text` and the accepted roles.
SiteRole ParseSiteRole(const std::string& text);

/// The topics a role may publish and subscribe to: its grant in the permissions document
/// (everything else is denied).
struct SiteGrant {
  std::vector<std::string> publish;
  std::vector<std::string> subscribe;
};
SiteGrant GrantOf(SiteRole role);

/// The file names inside a host's folder (the folder's layout is written here once).
struct SiteFiles {
  static constexpr const char* kConfig = "site.conf";             ///< this file's keys, below
  static constexpr const char* kIdentityCa = "identity_ca.pem";   ///< the site CA's certificate
  static constexpr const char* kIdentity = "identity.pem";        ///< this host's certificate
  static constexpr const char* kPrivateKey = "identity.key";      ///< its key, mode 0600
  static constexpr const char* kGovernance = "governance.p7s";    ///< signed by the site CA
  static constexpr const char* kPermissions = "permissions.p7s";  ///< this host's grant, signed
  static constexpr const char* kProfile = "dds-profile.xml";      ///< derived, at each start
};

/// A host's `site.conf`: one `key=value` per line, `#` comments.
struct SiteHostConfig {
  std::string site;  ///< site name (the CA's and the documents' name)
  std::string host;  ///< host name, the folder's name and the certificate's CN
  SiteRole role = SiteRole::kStation;
  std::string address;             ///< this host's IPv4 address on the site network
  std::vector<std::string> peers;  ///< IPv4 addresses it announces itself to (the robot PC's)
  int domain_id = 0;               ///< DDS domain, 0..232
};

/// Writes `dir/site.conf` (mode 0644).
/// @throws std::runtime_error naming the file if it cannot be written.
void WriteSiteHostConfig(const std::string& dir, const SiteHostConfig& config);

/// Reads `dir/site.conf`.
/// @throws std::runtime_error naming the file, the line and what was expected.
SiteHostConfig ReadSiteHostConfig(const std::string& dir);

/// Checks a site's or host's name (it becomes a folder's name and a certificate's CN): 1 to 64
/// letters, digits, '-', '_' or '.', not starting with '.' or '-'.
/// @throws std::invalid_argument naming `what` and `text`.
void CheckSiteName(const std::string& text, const std::string& what);

/// Checks that `text` is a dotted IPv4 address.
/// @throws std::invalid_argument naming `what` and `text`.
void CheckIpv4Address(const std::string& text, const std::string& what);

/// A host folder made into a participant profile.
struct SiteProfile {
  SiteHostConfig config;
  DdsProfile profile;  ///< `dir/dds-profile.xml`, its participant profile (named per folder)
};

/// Checks a host folder (every file there, the folder 0700 and the key 0600 and owned by this
/// user, as ssh does) and writes its DDS profile, `dir/dds-profile.xml`: UDPv4 on the host's
/// address only, SIMPLE discovery announced by unicast to the peers (no multicast), no shared
/// memory, data sharing off, and DDS Security's builtin PKI-DH, Access-Permissions and
/// AES-GCM-GMAC plugins with the folder's files.
/// @throws std::runtime_error naming the folder or file and what was expected.
SiteProfile LoadSiteProfile(const std::string& dir);

/// The participant profile's name in the profile of host folder `dir` (absolute): one per folder,
/// as Fast DDS keeps every loaded profile by name for the whole process; `secured` false: its
/// unsecured variant's.
std::string SiteParticipantProfileName(const std::string& dir, bool secured = true);

/// The participant profile's text for `config` with the security files in `dir` (absolute).
/// `secured` false: the same addresses and discovery without the DDS Security properties (a
/// participant the site's governance refuses; hsc check-timing's unsecured figure across a link).
std::string SiteProfileXml(const SiteHostConfig& config, const std::string& dir,
                           bool secured = true);

/// Writes the unsecured variant of host folder `dir`'s profile to `xml_file` (the folder itself
/// is only read, its `site.conf`) and returns it.
/// @throws std::runtime_error naming the folder or the file.
DdsProfile WriteUnsecuredSiteProfile(const std::string& dir, const std::string& xml_file);

}  // namespace hsc::device
