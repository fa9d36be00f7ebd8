// perennial: long-term map-based LiDAR localization in changing environments.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "command_registry.hpp"
#include "perennial/core/error.hpp"
#include "perennial/map/map_lock.hpp"

int main(int argc, char** argv) {
  CLI::App app{"perennial: long-term map-based LiDAR localization in changing environments"};
  app.set_version_flag("--version", std::string(PERENNIAL_VERSION));
  app.require_subcommand(1);
  app.add_flag_callback(
      "-v,--verbose", [] { spdlog::set_level(spdlog::level::debug); }, "Log debug messages");
  for (auto& install : perennial::cli::command_installers()) install(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const perennial::map::MapLockedError& e) {  // another writer holds the map: try again later
    std::cerr << "perennial: error: " << e.what() << "\n";
    return 75;  // EX_TEMPFAIL
  } catch (const perennial::InputError& e) {
    std::cerr << "perennial: error: " << e.what() << "\n";
    return 2;
  } catch (const perennial::OptionsError& e) {
    std::cerr << "perennial: invalid option: " << e.what() << "\n";
    return 64;
  } catch (const std::exception& e) {
    std::cerr << "perennial: error: " << e.what() << "\n";
    return 1;
  }
  return perennial::cli::exit_code();
}
