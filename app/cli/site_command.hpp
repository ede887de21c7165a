#pragma once

// `hsc site init | add-host | renew`: the site's DDS Security credentials (README.md, "Deploying
// at a site"; app/site/site_credentials.hpp).

namespace CLI {
class App;
}  // namespace CLI

namespace hsc::app {

struct SubCommand;

/// `site` with its three sub-commands.
SubCommand AddSiteCommand(CLI::App& app);

}  // namespace hsc::app
