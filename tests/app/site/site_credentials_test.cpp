#include "hsc/app/site/site_credentials.hpp"

#include <gtest/gtest.h>
#include <openssl/bio.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <sys/stat.h>

#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>

#include "hsc/device/dds/site_profile.hpp"
#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::app {
namespace {

namespace fs = std::filesystem;
using device::SiteFiles;

std::string Read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

unsigned Mode(const fs::path& path) {
  struct stat st {};
  EXPECT_EQ(::stat(path.c_str(), &st), 0) << path;
  return st.st_mode & 0777;
}

struct CertFree {
  void operator()(X509* c) const { X509_free(c); }
};
using Cert = std::unique_ptr<X509, CertFree>;

Cert LoadCert(const fs::path& path) {
  const std::string text = Read(path);
  BIO* in = BIO_new_mem_buf(text.data(), static_cast<int>(text.size()));
  Cert cert(PEM_read_bio_X509(in, nullptr, nullptr, nullptr));
  BIO_free(in);
  return cert;
}

// OpenSSL's own chain verification of `leaf` against `ca` alone, at `when`: X509_V_OK or why not.
int VerifyError(X509* leaf, X509* ca, std::time_t when) {
  X509_STORE* store = X509_STORE_new();
  X509_STORE_add_cert(store, ca);
  X509_STORE_CTX* context = X509_STORE_CTX_new();
  X509_STORE_CTX_init(context, store, leaf, nullptr);
  X509_STORE_CTX_set_time(context, 0, when);
  const int error = X509_verify_cert(context) == 1 ? X509_V_OK : X509_STORE_CTX_get_error(context);
  X509_STORE_CTX_free(context);
  X509_STORE_free(store);
  return error;
}

bool VerifiesAgainst(X509* leaf, X509* ca, std::time_t when) {
  return VerifyError(leaf, ca, when) == X509_V_OK;
}

// The signed text of an S/MIME document if its signature verifies against `ca`, else "".
std::string VerifiedContent(const fs::path& smime, X509* ca) {
  const std::string text = Read(smime);
  BIO* in = BIO_new_mem_buf(text.data(), static_cast<int>(text.size()));
  BIO* content = nullptr;
  PKCS7* p7 = SMIME_read_PKCS7(in, &content);
  std::string verified;
  if (p7 != nullptr) {
    X509_STORE* store = X509_STORE_new();
    X509_STORE_add_cert(store, ca);
    BIO* out = BIO_new(BIO_s_mem());
    if (PKCS7_verify(p7, nullptr, store, content, out, PKCS7_TEXT) == 1) {
      char* data = nullptr;
      const long size = BIO_get_mem_data(out, &data);
      verified.assign(data, static_cast<std::size_t>(size));
    }
    BIO_free(out);
    X509_STORE_free(store);
    PKCS7_free(p7);
  }
  BIO_free(content);
  BIO_free(in);
  return verified;
}

std::string CommonName(X509* cert) {
  char text[128] = {};
  X509_NAME_get_text_by_NID(X509_get_subject_name(cert), NID_commonName, text, sizeof text);
  return text;
}

// The text between `<tag>` and `</tag>` (empty if absent).
std::string Section(const std::string& xml, const std::string& tag) {
  const auto begin = xml.find("<" + tag + ">");
  const auto end = xml.find("</" + tag + ">");
  if (begin == std::string::npos || end == std::string::npos) return "";
  return xml.substr(begin, end - begin);
}

SiteInitOptions Init(const fs::path& out) {
  return {.out_dir = out.string(),
          .site_name = "clinic-a",
          .robot_address = "10.213.9.1",
          .station_address = "10.213.9.2",
          .domain_id = 7};
}

class SiteCredentials : public ::testing::Test {
 protected:
  void SetUp() override { InitSite(Init(site_)); }
  test::TempDir dir_{"hsc-site"};
  fs::path site_ = dir_ / "site";
  Cert ca_ = nullptr;
  X509* Ca() {
    if (!ca_) ca_ = LoadCert(site_ / "ca" / "ca.pem");
    return ca_.get();
  }
};

TEST_F(SiteCredentials, InitMakesPrivateHostFoldersWithTheirOwnKeys) {
  for (const char* host : {"ca", "robot", "station"}) EXPECT_EQ(Mode(site_ / host), 0700u) << host;
  EXPECT_EQ(Mode(site_ / "ca" / "ca.key"), 0600u);
  for (const char* host : {"robot", "station"}) {
    EXPECT_EQ(Mode(site_ / host / SiteFiles::kPrivateKey), 0600u) << host;
    EXPECT_EQ(Mode(site_ / host / SiteFiles::kIdentity), 0644u) << host;
    EXPECT_FALSE(fs::exists(site_ / host / "ca.key")) << "the CA's key stays in ca/";
  }
  const std::string robot_key = Read(site_ / "robot" / SiteFiles::kPrivateKey);
  EXPECT_NE(robot_key.find("BEGIN PRIVATE KEY"), std::string::npos);
  EXPECT_NE(robot_key, Read(site_ / "station" / SiteFiles::kPrivateKey));
}

TEST_F(SiteCredentials, HostCertificatesAreTheSiteCasAndNameTheirHost) {
  for (const char* host : {"robot", "station"}) {
    const Cert cert = LoadCert(site_ / host / SiteFiles::kIdentity);
    ASSERT_TRUE(cert) << host;
    EXPECT_EQ(CommonName(cert.get()), host);
    EXPECT_TRUE(VerifiesAgainst(cert.get(), Ca(), std::time(nullptr))) << host;
    EXPECT_FALSE(VerifiesAgainst(cert.get(), Ca(), std::time(nullptr) + 400L * 86400))
        << "valid 365 days";
    EXPECT_EQ(Read(site_ / host / SiteFiles::kIdentityCa), Read(site_ / "ca" / "ca.pem"));
  }
}

TEST_F(SiteCredentials, GovernanceIsSignedAndProtectsDiscoveryLivelinessAndPayloads) {
  const std::string governance = VerifiedContent(site_ / "robot" / SiteFiles::kGovernance, Ca());
  ASSERT_FALSE(governance.empty()) << "the signature verifies with the site CA";
  EXPECT_NE(governance.find("<allow_unauthenticated_participants>false"), std::string::npos);
  EXPECT_NE(governance.find("<enable_join_access_control>true"), std::string::npos);
  for (const char* kind :
       {"discovery_protection_kind", "liveliness_protection_kind", "rtps_protection_kind",
        "metadata_protection_kind", "data_protection_kind"}) {
    EXPECT_NE(governance.find(std::string("<") + kind + ">ENCRYPT"), std::string::npos) << kind;
  }
  EXPECT_NE(governance.find("<id>7</id>"), std::string::npos) << "the site's domain";
}

TEST_F(SiteCredentials, OnlyTheStationWritesCommandsAndOnlyTheRobotWritesSamples) {
  const std::string station = VerifiedContent(site_ / "station" / SiteFiles::kPermissions, Ca());
  const std::string robot = VerifiedContent(site_ / "robot" / SiteFiles::kPermissions, Ca());
  ASSERT_FALSE(station.empty());
  ASSERT_FALSE(robot.empty());
  for (const char* topic : {"hsc_DeviceControl", "hsc_FilterCommand"}) {
    EXPECT_NE(Section(station, "publish").find(topic), std::string::npos) << topic;
    EXPECT_EQ(Section(robot, "publish").find(topic), std::string::npos) << topic;
    EXPECT_NE(Section(robot, "subscribe").find(topic), std::string::npos) << topic;
  }
  for (const char* topic : {"hsc_DeviceSamples", "hsc_DeviceStatus"}) {
    EXPECT_NE(Section(robot, "publish").find(topic), std::string::npos) << topic;
    EXPECT_EQ(Section(station, "publish").find(topic), std::string::npos) << topic;
  }
  EXPECT_NE(station.find("<default>DENY</default>"), std::string::npos);
  EXPECT_NE(station.find("CN=station"), std::string::npos) << "the grant names its subject";
}

TEST_F(SiteCredentials, AnotherSitesCaVerifiesNoneOfThisSitesFiles) {
  InitSite(Init(dir_ / "other"));
  const Cert other = LoadCert(dir_ / "other" / "ca" / "ca.pem");
  const Cert robot = LoadCert(site_ / "robot" / SiteFiles::kIdentity);
  EXPECT_FALSE(VerifiesAgainst(robot.get(), other.get(), std::time(nullptr)));
  EXPECT_TRUE(VerifiedContent(site_ / "robot" / SiteFiles::kPermissions, other.get()).empty());
}

TEST_F(SiteCredentials, AnObserverMayReadSamplesButWriteNothing) {
  AddSiteHost({.site_dir = site_.string(),
               .host = "viewer",
               .role = device::SiteRole::kObserver,
               .address = "10.213.9.3"});
  const std::string grant = VerifiedContent(site_ / "viewer" / SiteFiles::kPermissions, Ca());
  ASSERT_FALSE(grant.empty());
  EXPECT_TRUE(Section(grant, "publish").empty());
  EXPECT_NE(Section(grant, "subscribe").find("hsc_DeviceSamples"), std::string::npos);
  const device::SiteHostConfig config = device::ReadSiteHostConfig((site_ / "viewer").string());
  EXPECT_EQ(config.peers, std::vector<std::string>{"10.213.9.1"}) << "it finds the robot PC";
  EXPECT_EQ(config.domain_id, 7);
}

TEST_F(SiteCredentials, AHostStartingInThePastCanBeExpiredAlready) {
  AddSiteHost({.site_dir = site_.string(),
               .host = "old",
               .role = device::SiteRole::kStation,
               .address = "10.213.9.4",
               .valid_days = 1,
               .start_days = -3});
  const Cert cert = LoadCert(site_ / "old" / SiteFiles::kIdentity);
  EXPECT_EQ(VerifyError(cert.get(), Ca(), std::time(nullptr)), X509_V_ERR_CERT_HAS_EXPIRED);
  EXPECT_LT(X509_cmp_time(X509_get0_notBefore(cert.get()), nullptr), 0);
}

TEST_F(SiteCredentials, RenewalKeepsTheKeyAndExtendsTheCertificate) {
  const fs::path robot = site_ / "robot";
  const std::string key = Read(robot / SiteFiles::kPrivateKey);
  const std::time_t far = std::time(nullptr) + 700L * 86400;
  EXPECT_FALSE(VerifiesAgainst(LoadCert(robot / SiteFiles::kIdentity).get(), Ca(), far));
  RenewSiteHost(site_.string(), "robot", 1000);
  EXPECT_EQ(Read(robot / SiteFiles::kPrivateKey), key);
  EXPECT_TRUE(VerifiesAgainst(LoadCert(robot / SiteFiles::kIdentity).get(), Ca(), far));
  EXPECT_FALSE(VerifiedContent(robot / SiteFiles::kPermissions, Ca()).empty());
  EXPECT_EQ(Mode(robot / SiteFiles::kPrivateKey), 0600u);
}

void ExpectError(const std::function<void()>& call, const std::string& names) {
  try {
    call();
    ADD_FAILURE() << "no error; expected one naming " << names;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
  }
}

TEST_F(SiteCredentials, BadInputIsRefusedByNameAndChangesNothing) {
  const std::string before = Read(site_ / "robot" / SiteFiles::kIdentity);
  ExpectError([&] { InitSite(Init(site_)); }, "not an empty folder");
  EXPECT_EQ(Read(site_ / "robot" / SiteFiles::kIdentity), before);
  SiteInitOptions bad = Init(dir_ / "new");
  bad.robot_address = "robot.local";
  ExpectError([&] { InitSite(bad); }, "--robot-address 'robot.local'");
  bad = Init(dir_ / "new");
  bad.site_name = "../x";
  ExpectError([&] { InitSite(bad); }, "site name '../x'");
  bad = Init(dir_ / "new");
  bad.valid_days = 0;
  ExpectError([&] { InitSite(bad); }, "--valid-days 0");
  EXPECT_FALSE(fs::exists(dir_ / "new")) << "refused before anything was written";
  SiteHostOptions host{.site_dir = site_.string(), .host = "robot", .address = "10.213.9.5"};
  ExpectError([&] { AddSiteHost(host); }, "exists already");
  host.host = "x y";
  ExpectError([&] { AddSiteHost(host); }, "host name 'x y'");
  host = {.site_dir = (dir_ / "nowhere").string(), .host = "pc2", .address = "10.213.9.5"};
  ExpectError([&] { AddSiteHost(host); }, "no 'ca' folder");
  ExpectError([&] { RenewSiteHost(site_.string(), "ghost", 365); }, "ghost");
}

}  // namespace
}  // namespace hsc::app
