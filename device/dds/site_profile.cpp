#include "hsc/device/dds/site_profile.hpp"

#include "hsc/device/dds/topic_qos.hpp"

#include <arpa/inet.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

namespace hsc::device {
namespace {

namespace fs = std::filesystem;

std::string Trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  const auto last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

std::vector<std::string> SplitCommas(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ',')) {
    part = Trim(part);
    if (!part.empty()) parts.push_back(part);
  }
  return parts;
}

std::string JoinCommas(const std::vector<std::string>& parts) {
  std::string joined;
  for (const std::string& part : parts) joined += (joined.empty() ? "" : ",") + part;
  return joined;
}

void CheckPrivate(const fs::path& path, mode_t expected, const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw std::runtime_error("site folder: " + what + " '" + path.string() + "' is missing");
  }
  if ((st.st_mode & 0777) != expected || st.st_uid != ::geteuid()) {
    std::ostringstream mode;
    mode << std::oct << (st.st_mode & 0777);
    std::ostringstream want;
    want << std::oct << expected;
    throw std::runtime_error("site folder: " + what + " '" + path.string() + "' has mode 0" +
                             mode.str() + " and owner uid " + std::to_string(st.st_uid) +
                             ": expected mode 0" + want.str() + " and this user's (uid " +
                             std::to_string(::geteuid()) + ") (chmod 0" + want.str() + ")");
  }
}

std::string Property(const std::string& name, const std::string& value) {
  return "          <property><name>" + name + "</name><value>" + value + "</value></property>\n";
}

std::string UdpLocator(const std::string& address) {
  return "            <locator><udpv4><address>" + address + "</address></udpv4></locator>\n";
}

// Security: every participant authenticates with the site CA (PKI-DH), checks the signed
// governance and its own signed grant (Access-Permissions) and encrypts (AES-GCM-GMAC) as the
// governance says: discovery, liveliness and every topic's metadata and payload. `uri`: the
// host folder's, "file://DIR/".
std::string SecurityProperties(const std::string& uri) {
  const std::string a = "dds.sec.auth.builtin.PKI-DH.";
  const std::string p = "dds.sec.access.builtin.Access-Permissions.";
  return "        <propertiesPolicy>\n"
         "          <properties>\n" +
         Property("dds.sec.auth.plugin", "builtin.PKI-DH") +
         Property(a + "identity_ca", uri + SiteFiles::kIdentityCa) +
         Property(a + "identity_certificate", uri + SiteFiles::kIdentity) +
         Property(a + "private_key", uri + SiteFiles::kPrivateKey) +
         Property("dds.sec.access.plugin", "builtin.Access-Permissions") +
         Property(p + "permissions_ca", uri + SiteFiles::kIdentityCa) +
         Property(p + "governance", uri + SiteFiles::kGovernance) +
         Property(p + "permissions", uri + SiteFiles::kPermissions) +
         Property("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC") +
         "          </properties>\n"
         "        </propertiesPolicy>\n";
}

}  // namespace

const char* ToString(SiteRole role) {
  switch (role) {
    case SiteRole::kStation:
      return "station";
    case SiteRole::kRobot:
      return "robot";
    case SiteRole::kObserver:
      return "observer";
  }
  return "?";
}

SiteRole ParseSiteRole(const std::string& text) {
  if (text == "station") return SiteRole::kStation;
  if (text == "robot") return SiteRole::kRobot;
  if (text == "observer") return SiteRole::kObserver;
  throw std::invalid_argument("site role '" + text + "': expected station, robot or observer");
}

SiteGrant GrantOf(SiteRole role) {
  // The app's commands one way, the device's samples and status the other; the bare ping-pong
  // of hsc check-timing the same way round.
  const std::vector<std::string> station_writes = {kDeviceControlTopic, kFilterCommandTopic,
                                                   kTaskStateTopic, kHandleInputTopic, kPingTopic};
  const std::vector<std::string> robot_writes = {kDeviceSamplesTopic, kDeviceStatusTopic,
                                                 kPongTopic};
  switch (role) {
    case SiteRole::kStation:
      return {station_writes, robot_writes};
    case SiteRole::kRobot:
      return {robot_writes, station_writes};
    case SiteRole::kObserver:
      return {{}, {kDeviceSamplesTopic, kDeviceStatusTopic}};
  }
  return {};
}

void CheckSiteName(const std::string& text, const std::string& what) {
  const bool ok = !text.empty() && text.size() <= 64 && text[0] != '.' && text[0] != '-' &&
                  text.find_first_not_of(
                      "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                      "0123456789-_.") == std::string::npos;
  if (!ok) {
    throw std::invalid_argument(what + " '" + text +
                                "': expected 1 to 64 letters, digits, '-', '_' or '.', not "
                                "starting with '.' or '-'");
  }
}

void CheckIpv4Address(const std::string& text, const std::string& what) {
  in_addr parsed{};
  if (::inet_pton(AF_INET, text.c_str(), &parsed) != 1) {
    throw std::invalid_argument(what + " '" + text +
                                "': expected an IPv4 address such as 192.168.10.2");
  }
}

void WriteSiteHostConfig(const std::string& dir, const SiteHostConfig& config) {
  const fs::path file = fs::path(dir) / SiteFiles::kConfig;
  std::ofstream out(file, std::ios::trunc);
  out << "# HSC Trainer site host (hsc site init / add-host). The DDS profile is made from it\n"
         "# at each start; addresses may be edited here (README, \"Deploying at a site\").\n"
      << "site=" << config.site << "\n"
      << "host=" << config.host << "\n"
      << "role=" << ToString(config.role) << "\n"
      << "address=" << config.address << "\n"
      << "peers=" << JoinCommas(config.peers) << "\n"
      << "domain=" << config.domain_id << "\n";
  out.close();
  if (!out) throw std::runtime_error("site file '" + file.string() + "': could not write it");
  fs::permissions(file, fs::perms(0644));
}

SiteHostConfig ReadSiteHostConfig(const std::string& dir) {
  const fs::path file = fs::path(dir) / SiteFiles::kConfig;
  std::ifstream in(file);
  if (!in) {
    throw std::runtime_error("site folder '" + dir + "': no readable " + SiteFiles::kConfig +
                             " (expected a host folder made by hsc site init or add-host)");
  }
  std::map<std::string, std::string> values;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    line = Trim(line);
    if (line.empty() || line[0] == '#') continue;
    const auto eq = line.find('=');
    const std::string where = file.string() + ":" + std::to_string(number);
    if (eq == std::string::npos) {
      throw std::runtime_error(where + ": '" + line + "': expected key=value");
    }
    const std::string key = Trim(line.substr(0, eq));
    static const std::set<std::string> kKeys = {"site",    "host",  "role",
                                                "address", "peers", "domain"};
    if (kKeys.count(key) == 0) {
      throw std::runtime_error(where + ": unknown key '" + key +
                               "' (expected site, host, role, address, peers or domain)");
    }
    if (!values.emplace(key, Trim(line.substr(eq + 1))).second) {
      throw std::runtime_error(where + ": key '" + key + "' given twice");
    }
  }
  const std::string where = file.string();
  auto need = [&](const char* key) -> const std::string& {
    const auto it = values.find(key);
    if (it == values.end()) throw std::runtime_error(where + ": no '" + key + "=' line");
    return it->second;
  };
  SiteHostConfig config;
  try {
    config.site = need("site");
    CheckSiteName(config.site, "site name");
    config.host = need("host");
    CheckSiteName(config.host, "host name");
    config.role = ParseSiteRole(need("role"));
    config.address = need("address");
    CheckIpv4Address(config.address, "address");
    config.peers = SplitCommas(need("peers"));
    for (const std::string& peer : config.peers) CheckIpv4Address(peer, "peer");
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(where + ": " + e.what());
  }
  const std::string& domain = need("domain");
  std::size_t used = 0;
  int id = -1;
  try {
    id = std::stoi(domain, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != domain.size() || domain.empty() || id < 0 || id > 232) {
    throw std::runtime_error(where + ": domain '" + domain +
                             "': expected a DDS domain id 0 to 232");
  }
  config.domain_id = id;
  return config;
}

std::string SiteParticipantProfileName(const std::string& dir, bool secured) {
  // Fast DDS keeps every loaded profile by name for the whole process: one name per folder
  // (and another for its unsecured variant).
  std::ostringstream name;
  name << "hsc_site_" << std::hex << std::hash<std::string>{}(dir) << (secured ? "" : "_plain");
  return name.str();
}

std::string SiteProfileXml(const SiteHostConfig& config, const std::string& dir, bool secured) {
  const std::string uri = "file://" + dir + "/";
  const std::string name = SiteParticipantProfileName(dir, secured);
  std::string peers;
  for (const std::string& peer : config.peers) peers += UdpLocator(peer);
  return "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n"
         "<!-- Made by HSC Trainer from " +
         std::string(SiteFiles::kConfig) +
         " at each start (README, \"Deploying at a site\"); edits here are lost. -->\n"
         "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">\n"
         "  <profiles>\n"
         "    <transport_descriptors>\n"
         "      <transport_descriptor>\n"
         "        <transport_id>" +
         name +
         "_udp</transport_id>\n"
         "        <type>UDPv4</type>\n"
         "        <interfaceWhiteList><address>" +
         config.address +
         "</address></interfaceWhiteList>\n"
         "      </transport_descriptor>\n"
         "    </transport_descriptors>\n"
         "    <participant profile_name=\"" +
         name +
         "\">\n"
         "      <rtps>\n"
         "        <useBuiltinTransports>false</useBuiltinTransports>\n"
         "        <userTransports><transport_id>" +
         name +
         "_udp</transport_id></userTransports>\n"
         "        <builtin>\n"
         "          <discovery_config>\n"
         "            <discoveryProtocol>SIMPLE</discoveryProtocol>\n"
         "            <leaseDuration><sec>10</sec></leaseDuration>\n"
         "            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>\n"
         "          </discovery_config>\n"
         "          <metatrafficUnicastLocatorList>\n" +
         UdpLocator(config.address) +
         "          </metatrafficUnicastLocatorList>\n"
         "          <initialPeersList>\n" +
         UdpLocator(config.address) + peers +
         "          </initialPeersList>\n"
         "        </builtin>\n"
         "        <defaultUnicastLocatorList>\n" +
         UdpLocator(config.address) + "        </defaultUnicastLocatorList>\n" +
         (secured ? SecurityProperties(uri) : std::string()) +
         "      </rtps>\n"
         "    </participant>\n"
         "    <data_writer profile_name=\"" +
         name +
         "_writer\" is_default_profile=\"true\">\n"
         "      <qos><data_sharing><kind>OFF</kind></data_sharing></qos>\n"
         "    </data_writer>\n"
         "    <data_reader profile_name=\"" +
         name +
         "_reader\" is_default_profile=\"true\">\n"
         "      <qos><data_sharing><kind>OFF</kind></data_sharing></qos>\n"
         "    </data_reader>\n"
         "  </profiles>\n"
         "</dds>\n";
}

SiteProfile LoadSiteProfile(const std::string& dir) {
  std::error_code error;
  const fs::path folder = fs::absolute(dir, error);
  if (error || !fs::is_directory(folder)) {
    throw std::runtime_error("site folder '" + dir +
                             "': not a folder (expected a host folder "
                             "made by hsc site init or add-host)");
  }
  SiteProfile site;
  site.config = ReadSiteHostConfig(folder.string());
  CheckPrivate(folder, 0700, "host folder");
  CheckPrivate(folder / SiteFiles::kPrivateKey, 0600, "private key");
  for (const char* name : {SiteFiles::kIdentityCa, SiteFiles::kIdentity, SiteFiles::kGovernance,
                           SiteFiles::kPermissions}) {
    if (!fs::is_regular_file(folder / name)) {
      throw std::runtime_error("site folder '" + folder.string() + "': " + name +
                               " is missing (expected the files hsc site init writes)");
    }
  }
  const fs::path xml = folder / SiteFiles::kProfile;
  {
    std::ofstream out(xml, std::ios::trunc);
    out << SiteProfileXml(site.config, folder.string());
    out.close();
    if (!out) throw std::runtime_error("site file '" + xml.string() + "': could not write it");
  }
  site.profile = {xml.string(), SiteParticipantProfileName(folder.string())};
  return site;
}

DdsProfile WriteUnsecuredSiteProfile(const std::string& dir, const std::string& xml_file) {
  const std::string folder = fs::absolute(dir).string();
  const SiteHostConfig config = ReadSiteHostConfig(folder);
  std::ofstream out(xml_file, std::ios::trunc);
  out << SiteProfileXml(config, folder, false);
  out.close();
  if (!out) throw std::runtime_error("DDS profile file '" + xml_file + "': could not write it");
  return {xml_file, SiteParticipantProfileName(folder, false)};
}

}  // namespace hsc::device
