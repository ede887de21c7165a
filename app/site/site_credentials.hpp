#pragma once

// The site's credentials for DDS Security (README.md, "Deploying at a site"): `hsc site init`
// makes a site certificate authority and the robot PC's and the operator station's host folders,
// `hsc site add-host` another host, `hsc site renew` a host's certificate and grant for its
// existing key. Each host folder holds that host's key (made there, mode 0600, never copied
// anywhere else), its certificate, the CA's certificate, the site's signed governance and the
// host's signed permissions (device/dds/site_profile.hpp reads it).
//
//   DIR/ca/        ca.pem, ca.key (0600), serial — the site's CA, kept off both PCs' DDS folders
//   DIR/robot/     site.conf, identity_ca.pem, identity.pem, identity.key (0600),
//                  governance.p7s, permissions.p7s
//   DIR/station/   the same for the operator station

#include <string>

#include "hsc/device/dds/site_profile.hpp"

namespace hsc::app {

/// What `hsc site init` makes.
struct SiteInitOptions {
  std::string out_dir;  ///< must not exist, or be an empty folder
  std::string site_name = "clinic";
  std::string robot_address;    ///< the robot PC's IPv4 address on the site network
  std::string station_address;  ///< the operator station's
  int domain_id = 0;            ///< DDS domain of the site, 0..232
  int valid_days = 365;         ///< the host certificates' and grants' validity
  int ca_valid_days = 3650;     ///< the CA's
};

/// What `hsc site add-host` (and `renew`) makes.
struct SiteHostOptions {
  std::string site_dir;  ///< made by InitSite
  std::string host;      ///< the folder's name and the certificate's CN
  device::SiteRole role = device::SiteRole::kStation;
  std::string address;  ///< its IPv4 address on the site network
  int valid_days = 365;
  int start_days = 0;  ///< validity starts this many days from now (negative: in the past)
};

/// Makes the CA and the `robot` and `station` host folders.
/// @throws std::runtime_error naming what was wrong (an existing, non-empty folder; a bad
/// address, name, domain or validity) before anything is written.
void InitSite(const SiteInitOptions& options);

/// Makes `site_dir/host` with a new key, a certificate from the site CA, the site's governance
/// and the role's signed grant. Its peers are the robot PC's address (the robot announces itself
/// to no one: the stations find it).
/// @throws std::runtime_error if the host exists, the site has no CA, or an option is bad.
void AddSiteHost(const SiteHostOptions& options);

/// Renews `site_dir/host`: a new certificate for the key it has (the key never moves) and a
/// new signed grant, both valid `valid_days` from now. Role and address stay as they are.
/// @throws std::runtime_error if the host or the CA is missing, or `valid_days` is bad.
void RenewSiteHost(const std::string& site_dir, const std::string& host, int valid_days);

}  // namespace hsc::app
