#include "hsc/app/site/site_credentials.hpp"

#include <fcntl.h>
#include <openssl/bio.h>
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace hsc::app {
namespace {

namespace fs = std::filesystem;
using device::SiteFiles;
using device::SiteHostConfig;
using device::SiteRole;

constexpr const char* kCaFolder = "ca";
constexpr const char* kCaCertificate = "ca.pem";
constexpr const char* kCaKey = "ca.key";
constexpr const char* kRobotHost = "robot";
constexpr const char* kStationHost = "station";
constexpr int kMaxValidDays = 36500;

struct BioFree {
  void operator()(BIO* b) const { BIO_free_all(b); }
};
struct KeyFree {
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};
struct CertFree {
  void operator()(X509* c) const { X509_free(c); }
};
struct Pkcs7Free {
  void operator()(PKCS7* p) const { PKCS7_free(p); }
};
using Bio = std::unique_ptr<BIO, BioFree>;
using Key = std::unique_ptr<EVP_PKEY, KeyFree>;
using Cert = std::unique_ptr<X509, CertFree>;
using Pkcs7 = std::unique_ptr<PKCS7, Pkcs7Free>;

[[noreturn]] void Fail(const std::string& what) {
  const unsigned long code = ERR_get_error();
  std::string detail;
  if (code != 0) {
    char text[256];
    ERR_error_string_n(code, text, sizeof text);
    detail = std::string(" (OpenSSL: ") + text + ")";
  }
  ERR_clear_error();
  throw std::runtime_error(what + detail);
}

std::string BioText(BIO* bio) {
  char* data = nullptr;
  const long size = BIO_get_mem_data(bio, &data);
  return std::string(data, static_cast<std::size_t>(size));
}

std::string ReadText(const fs::path& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(what + " '" + path.string() + "' is missing or unreadable");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Writes `text` to `path` with `mode`, replacing it atomically (a temporary file renamed over
// it), so a failed renewal leaves the old file. Keys use WriteNewKey instead.
void WriteFileAtomically(const fs::path& path, const std::string& text, mode_t mode) {
  const fs::path temporary = path.string() + ".new";
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, mode);
  if (fd < 0) throw std::runtime_error("site file '" + temporary.string() + "': cannot create it");
  const bool written = ::fchmod(fd, mode) == 0 &&
                       ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) &&
                       ::fsync(fd) == 0;
  ::close(fd);
  if (!written || ::rename(temporary.c_str(), path.c_str()) != 0) {
    ::unlink(temporary.c_str());
    throw std::runtime_error("site file '" + path.string() + "': could not write it");
  }
}

// A private key is created once, mode 0600 from the first byte, and never overwritten.
void WriteNewKey(const fs::path& path, EVP_PKEY* key) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) throw std::runtime_error("private key '" + path.string() + "': cannot create it");
  Bio out(BIO_new(BIO_s_mem()));
  const bool encoded =
      out && PEM_write_bio_PrivateKey(out.get(), key, nullptr, nullptr, 0, nullptr, nullptr) == 1;
  const std::string text = encoded ? BioText(out.get()) : std::string();
  const bool written = encoded && ::fchmod(fd, 0600) == 0 &&
                       ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) &&
                       ::fsync(fd) == 0;
  ::close(fd);
  if (!written) {
    ::unlink(path.c_str());
    Fail("private key '" + path.string() + "': could not write it");
  }
}

void MakePrivateFolder(const fs::path& path) {
  if (::mkdir(path.c_str(), 0700) != 0 || ::chmod(path.c_str(), 0700) != 0) {
    throw std::runtime_error("site folder '" + path.string() + "': cannot create it");
  }
}

Key NewKey() {
  // ECDSA P-256: what Fast DDS's PKI-DH signs with, and small.
  Key key(EVP_PKEY_Q_keygen(nullptr, nullptr, "EC", "P-256"));
  if (!key) Fail("could not make an EC P-256 key");
  return key;
}

Key ReadKey(const fs::path& path) {
  const std::string text = ReadText(path, "private key");
  Bio in(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  Key key(PEM_read_bio_PrivateKey(in.get(), nullptr, nullptr, nullptr));
  if (!key) Fail("private key '" + path.string() + "': not a PEM private key");
  return key;
}

Cert ReadCertificate(const fs::path& path) {
  const std::string text = ReadText(path, "certificate");
  Bio in(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  Cert cert(PEM_read_bio_X509(in.get(), nullptr, nullptr, nullptr));
  if (!cert) Fail("certificate '" + path.string() + "': not a PEM certificate");
  return cert;
}

std::string CertificatePem(X509* cert) {
  Bio out(BIO_new(BIO_s_mem()));
  if (!out || PEM_write_bio_X509(out.get(), cert) != 1) Fail("could not encode a certificate");
  return BioText(out.get());
}

// The subject as Fast DDS compares it with a grant's subject_name (RFC 2253).
std::string SubjectRfc2253(X509* cert) {
  Bio out(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(out.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253);
  return BioText(out.get());
}

void AddExtension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX context;
  X509V3_set_ctx_nodb(&context);
  X509V3_set_ctx(&context, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* extension = X509V3_EXT_conf_nid(nullptr, &context, nid, value);
  if (extension == nullptr || X509_add_ext(cert, extension, -1) != 1) {
    X509_EXTENSION_free(extension);
    Fail(std::string("could not add the certificate extension ") + value);
  }
  X509_EXTENSION_free(extension);
}

struct Validity {
  std::time_t not_before;
  std::time_t not_after;
};

Validity ValidityFromNow(int start_days, int valid_days) {
  const std::time_t now = std::time(nullptr);
  const std::time_t start = now + static_cast<std::time_t>(start_days) * 86400;
  return {start, start + static_cast<std::time_t>(valid_days) * 86400};
}

// A certificate for `key` with subject CN=`common_name`, O=`site`, from `issuer` (null: self-
// signed, the CA).
Cert Issue(const std::string& common_name, const std::string& site, EVP_PKEY* key, X509* issuer,
           EVP_PKEY* issuer_key, const Validity& validity, bool is_ca) {
  Cert cert(X509_new());
  if (!cert || X509_set_version(cert.get(), 2) != 1) Fail("could not make a certificate");
  unsigned char serial[8];
  if (RAND_bytes(serial, sizeof serial) != 1) Fail("no random serial number");
  serial[0] &= 0x7f;
  BIGNUM* number = BN_bin2bn(serial, sizeof serial, nullptr);
  BN_to_ASN1_INTEGER(number, X509_get_serialNumber(cert.get()));
  BN_free(number);
  std::time_t before = validity.not_before;
  std::time_t after = validity.not_after;
  X509_time_adj_ex(X509_getm_notBefore(cert.get()), 0, 0, &before);
  X509_time_adj_ex(X509_getm_notAfter(cert.get()), 0, 0, &after);
  X509_NAME* name = X509_get_subject_name(cert.get());
  const auto* cn = reinterpret_cast<const unsigned char*>(common_name.c_str());
  const auto* o = reinterpret_cast<const unsigned char*>(site.c_str());
  if (X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_UTF8, cn, -1, -1, 0) != 1 ||
      X509_NAME_add_entry_by_txt(name, "O", MBSTRING_UTF8, o, -1, -1, 0) != 1) {
    Fail("could not name the certificate '" + common_name + "'");
  }
  X509* signer = issuer != nullptr ? issuer : cert.get();
  X509_set_issuer_name(cert.get(), X509_get_subject_name(signer));
  X509_set_pubkey(cert.get(), key);
  if (is_ca) {
    // The CA signs the certificates and (digitalSignature, S/MIME) the DDS Security documents.
    AddExtension(cert.get(), signer, NID_basic_constraints, "critical,CA:TRUE");
    AddExtension(cert.get(), signer, NID_key_usage,
                 "critical,keyCertSign,cRLSign,digitalSignature");
  } else {
    AddExtension(cert.get(), signer, NID_basic_constraints, "critical,CA:FALSE");
    AddExtension(cert.get(), signer, NID_key_usage, "critical,digitalSignature,keyAgreement");
  }
  AddExtension(cert.get(), signer, NID_subject_key_identifier, "hash");
  if (X509_sign(cert.get(), issuer_key, EVP_sha256()) == 0) {
    Fail("could not sign the certificate '" + common_name + "'");
  }
  return cert;
}

// S/MIME, detached signature over the text: what Fast DDS's Access-Permissions plugin reads
// (the same as `openssl smime -sign -text`).
std::string SignSmime(const std::string& document, X509* ca, EVP_PKEY* ca_key) {
  const int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  Bio in(BIO_new_mem_buf(document.data(), static_cast<int>(document.size())));
  Pkcs7 signature(PKCS7_sign(ca, ca_key, nullptr, in.get(), flags));
  if (!signature) Fail("could not sign a DDS Security document");
  Bio out(BIO_new(BIO_s_mem()));
  if (SMIME_write_PKCS7(out.get(), signature.get(), in.get(), flags) != 1) {
    Fail("could not write a signed DDS Security document");
  }
  return BioText(out.get());
}

std::string DdsTime(std::time_t when) {
  std::tm utc{};
  gmtime_r(&when, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &utc);
  return text;
}

std::string DomainXml(int domain_id, const std::string& indent) {
  return indent + "<domains><id>" + std::to_string(domain_id) + "</id></domains>\n";
}

// The site's rules (DDS Security 1.1, governance): no unauthenticated participant, join access
// control, discovery, liveliness and every message encrypted; every hsc topic with read and
// write access control and its metadata and payload encrypted.
std::string GovernanceXml(int domain_id) {
  return "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"omg_shared_ca_governance.xsd\">\n"
         "  <domain_access_rules>\n"
         "    <domain_rule>\n" +
         DomainXml(domain_id, "      ") +
         "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
         "      <enable_join_access_control>true</enable_join_access_control>\n"
         "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
         "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
         "      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>\n"
         "      <topic_access_rules>\n"
         "        <topic_rule>\n"
         "          <topic_expression>hsc_*</topic_expression>\n"
         "          <enable_discovery_protection>true</enable_discovery_protection>\n"
         "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
         "          <enable_read_access_control>true</enable_read_access_control>\n"
         "          <enable_write_access_control>true</enable_write_access_control>\n"
         "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
         "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
         "        </topic_rule>\n"
         "      </topic_access_rules>\n"
         "    </domain_rule>\n"
         "  </domain_access_rules>\n"
         "</dds>\n";
}

std::string TopicsXml(const std::vector<std::string>& topics) {
  std::string xml;
  for (const std::string& topic : topics) xml += "            <topic>" + topic + "</topic>\n";
  return xml;
}

// One host's grant: its subject, its validity (the certificate's), the role's topics, and
// everything else denied.
std::string PermissionsXml(const std::string& host, const std::string& subject,
                           const Validity& validity, SiteRole role, int domain_id) {
  const device::SiteGrant grant = device::GrantOf(role);
  std::string rule;
  if (!grant.publish.empty()) {
    rule += "          <publish>\n            <topics>\n" + TopicsXml(grant.publish) +
            "            </topics>\n          </publish>\n";
  }
  if (!grant.subscribe.empty()) {
    rule += "          <subscribe>\n            <topics>\n" + TopicsXml(grant.subscribe) +
            "            </topics>\n          </subscribe>\n";
  }
  return "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"omg_shared_ca_permissions.xsd\">\n"
         "  <permissions>\n"
         "    <grant name=\"" +
         host + "_" + device::ToString(role) +
         "\">\n"
         "      <subject_name>" +
         subject +
         "</subject_name>\n"
         "      <validity>\n"
         "        <not_before>" +
         DdsTime(validity.not_before) +
         "</not_before>\n"
         "        <not_after>" +
         DdsTime(validity.not_after) +
         "</not_after>\n"
         "      </validity>\n"
         "      <allow_rule>\n" +
         DomainXml(domain_id, "        ") + rule +
         "      </allow_rule>\n"
         "      <default>DENY</default>\n"
         "    </grant>\n"
         "  </permissions>\n"
         "</dds>\n";
}

void CheckValidDays(int days, const std::string& what) {
  if (days < 1 || days > kMaxValidDays) {
    throw std::runtime_error(what + " " + std::to_string(days) + ": expected 1 to " +
                             std::to_string(kMaxValidDays) + " days");
  }
}

void CheckName(const std::string& text, const std::string& what) {
  try {
    device::CheckSiteName(text, what);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
}

void CheckAddress(const std::string& text, const std::string& what) {
  try {
    device::CheckIpv4Address(text, what);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
}

struct SiteCa {
  Cert certificate;
  Key key;
};

SiteCa ReadCa(const std::string& site_dir) {
  const fs::path folder = fs::path(site_dir) / kCaFolder;
  if (!fs::is_directory(folder)) {
    throw std::runtime_error("site folder '" + site_dir + "': no '" + kCaFolder +
                             "' folder (expected a folder made by hsc site init)");
  }
  return {ReadCertificate(folder / kCaCertificate), ReadKey(folder / kCaKey)};
}

// The certificate, grant, CA certificate and governance of a host whose folder and key exist.
void WriteHostDocuments(const fs::path& folder, const SiteHostConfig& config, const SiteCa& ca,
                        EVP_PKEY* key, const Validity& validity) {
  Cert cert =
      Issue(config.host, config.site, key, ca.certificate.get(), ca.key.get(), validity, false);
  WriteFileAtomically(folder / SiteFiles::kIdentity, CertificatePem(cert.get()), 0644);
  WriteFileAtomically(folder / SiteFiles::kIdentityCa, CertificatePem(ca.certificate.get()), 0644);
  WriteFileAtomically(
      folder / SiteFiles::kGovernance,
      SignSmime(GovernanceXml(config.domain_id), ca.certificate.get(), ca.key.get()), 0644);
  const std::string permissions = PermissionsXml(config.host, SubjectRfc2253(cert.get()), validity,
                                                 config.role, config.domain_id);
  WriteFileAtomically(folder / SiteFiles::kPermissions,
                      SignSmime(permissions, ca.certificate.get(), ca.key.get()), 0644);
}

void MakeHost(const SiteHostConfig& config, const fs::path& site_dir, const SiteCa& ca,
              const Validity& validity) {
  const fs::path folder = site_dir / config.host;
  if (fs::exists(folder)) {
    throw std::runtime_error("site host '" + folder.string() +
                             "' exists already (renew it with hsc site renew)");
  }
  MakePrivateFolder(folder);
  const Key key = NewKey();
  WriteNewKey(folder / SiteFiles::kPrivateKey, key.get());
  WriteHostDocuments(folder, config, ca, key.get(), validity);
  device::WriteSiteHostConfig(folder.string(), config);
}

}  // namespace

void InitSite(const SiteInitOptions& options) {
  CheckName(options.site_name, "site name");
  CheckAddress(options.robot_address, "--robot-address");
  CheckAddress(options.station_address, "--station-address");
  if (options.domain_id < 0 || options.domain_id > 232) {
    throw std::runtime_error("DDS domain id " + std::to_string(options.domain_id) +
                             ": expected 0 to 232");
  }
  CheckValidDays(options.valid_days, "--valid-days");
  CheckValidDays(options.ca_valid_days, "--ca-valid-days");
  const fs::path out(options.out_dir);
  if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out))) {
    throw std::runtime_error("--out '" + options.out_dir +
                             "': exists and is not an empty folder (expected a new folder; "
                             "nothing there was changed)");
  }
  if (!fs::exists(out)) {
    std::error_code error;
    fs::create_directories(out, error);
    if (error) {
      throw std::runtime_error("--out '" + options.out_dir + "': cannot create it (" +
                               error.message() + ")");
    }
  }
  fs::permissions(out, fs::perms(0755));
  const fs::path ca_folder = out / kCaFolder;
  MakePrivateFolder(ca_folder);
  SiteCa ca;
  ca.key = NewKey();
  ca.certificate = Issue(options.site_name + " site CA", options.site_name, ca.key.get(), nullptr,
                         ca.key.get(), ValidityFromNow(0, options.ca_valid_days), true);
  WriteNewKey(ca_folder / kCaKey, ca.key.get());
  WriteFileAtomically(ca_folder / kCaCertificate, CertificatePem(ca.certificate.get()), 0644);

  const Validity validity = ValidityFromNow(0, options.valid_days);
  MakeHost({.site = options.site_name,
            .host = kRobotHost,
            .role = SiteRole::kRobot,
            .address = options.robot_address,
            .peers = {options.station_address},
            .domain_id = options.domain_id},
           out, ca, validity);
  MakeHost({.site = options.site_name,
            .host = kStationHost,
            .role = SiteRole::kStation,
            .address = options.station_address,
            .peers = {options.robot_address},
            .domain_id = options.domain_id},
           out, ca, validity);
}

void AddSiteHost(const SiteHostOptions& options) {
  CheckName(options.host, "host name");
  CheckAddress(options.address, "--address");
  CheckValidDays(options.valid_days, "--valid-days");
  const SiteCa ca = ReadCa(options.site_dir);
  const SiteHostConfig robot =
      device::ReadSiteHostConfig((fs::path(options.site_dir) / kRobotHost).string());
  SiteHostConfig config{.site = robot.site,
                        .host = options.host,
                        .role = options.role,
                        .address = options.address,
                        .peers = {robot.address},
                        .domain_id = robot.domain_id};
  MakeHost(config, options.site_dir, ca, ValidityFromNow(options.start_days, options.valid_days));
}

void RenewSiteHost(const std::string& site_dir, const std::string& host, int valid_days) {
  CheckName(host, "host name");
  CheckValidDays(valid_days, "--valid-days");
  const SiteCa ca = ReadCa(site_dir);
  const fs::path folder = fs::path(site_dir) / host;
  const SiteHostConfig config = device::ReadSiteHostConfig(folder.string());
  const Key key = ReadKey(folder / SiteFiles::kPrivateKey);
  WriteHostDocuments(folder, config, ca, key.get(), ValidityFromNow(0, valid_days));
}

}  // namespace hsc::app
