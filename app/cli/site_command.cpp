#include "hsc/app/cli/site_command.hpp"

#include <CLI/CLI.hpp>
#include <memory>
#include <ostream>
#include <string>

#include "hsc/app/cli/command_line.hpp"
#include "hsc/app/site/site_credentials.hpp"

namespace hsc::app {

SubCommand AddSiteCommand(CLI::App& app) {
  struct Options {
    SiteInitOptions init;
    SiteHostOptions host;
    std::string role = "station";
    CLI::App* init_cmd = nullptr;
    CLI::App* add_cmd = nullptr;
    CLI::App* renew_cmd = nullptr;
  };
  auto o = std::make_shared<Options>();
  auto* site = app.add_subcommand(
      "site", "the site's DDS Security credentials: a CA, and each PC's identity and grant");
  site->require_subcommand(1);

  o->init_cmd = site->add_subcommand(
      "init", "a new site: its CA and the robot PC's and the operator station's host folders");
  CLI::App* init = o->init_cmd;
  init->add_option("--out", o->init.out_dir, "new folder for the site")->required();
  init->add_option("--robot-address", o->init.robot_address,
                   "the robot PC's IPv4 address on the site network")
      ->required();
  init->add_option("--station-address", o->init.station_address,
                   "the operator station's IPv4 address on the site network")
      ->required();
  init->add_option("--name", o->init.site_name, "site name (default clinic)");
  init->add_option("--domain", o->init.domain_id, "DDS domain id of the site (default 0)")
      ->check(CLI::Range(0, 232));
  init->add_option("--valid-days", o->init.valid_days,
                   "validity of the host certificates and grants (default 365)");
  init->add_option("--ca-valid-days", o->init.ca_valid_days, "validity of the CA (default 3650)");

  o->add_cmd = site->add_subcommand("add-host", "another PC of the site (a new key made here)");
  CLI::App* add = o->add_cmd;
  add->add_option("--site", o->host.site_dir, "the site's folder (hsc site init)")->required();
  add->add_option("--name", o->host.host, "host name: its folder and certificate name")->required();
  add->add_option("--role", o->role, "station, robot or observer (reads, writes nothing)")
      ->check(CLI::IsMember({"station", "robot", "observer"}));
  add->add_option("--address", o->host.address, "its IPv4 address on the site network")->required();
  add->add_option("--valid-days", o->host.valid_days, "validity (default 365)");

  o->renew_cmd = site->add_subcommand(
      "renew", "a host's new certificate and grant for the key it has (before they expire)");
  CLI::App* renew = o->renew_cmd;
  renew->add_option("--site", o->host.site_dir, "the site's folder")->required();
  renew->add_option("--name", o->host.host, "host name")->required();
  renew->add_option("--valid-days", o->host.valid_days, "validity from today (default 365)");

  return {site, [o](std::ostream& out) {
            if (o->init_cmd->parsed()) {
              InitSite(o->init);
              out << "site '" << o->init.site_name << "' in " << o->init.out_dir
                  << ": ca/ (keep it off the network), robot/ (to the robot PC), station/ (to "
                     "the operator station)\n";
            } else if (o->add_cmd->parsed()) {
              o->host.role = device::ParseSiteRole(o->role);
              AddSiteHost(o->host);
              out << "host '" << o->host.host << "' (" << o->role << ") in " << o->host.site_dir
                  << "/" << o->host.host << "\n";
            } else {
              RenewSiteHost(o->host.site_dir, o->host.host, o->host.valid_days);
              out << "renewed '" << o->host.host << "' for " << o->host.valid_days
                  << " days; copy identity.pem and permissions.p7s to that PC's folder\n";
            }
            return 0;
          }};
}

}  // namespace hsc::app
