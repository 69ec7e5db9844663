#pragma once
// The TLS fixture of the e2e tests (tests/e2e) and the server session tests (tests/server/net).
// Makes a throw-away PKI with scripts/make-certs.sh (the deployment's own tool): CA, server,
// devices robot-1 / robot-2 / intruder, and a second CA for negative tests. ctest runs each test
// in its own process, so the PKI is made once into a private folder and renamed into a shared
// one (rename is atomic: concurrent tests either win or reuse the winner's). Needs
// EDGEGRASP_SOURCE_DIR, which edgegrasp_add_test defines for every test.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace edgegrasp::test_support {

inline const std::string& test_pki_dir() {
  static const std::string dir = [] {
    const auto tmp = std::filesystem::temp_directory_path();
    const auto shared = tmp / ("edgegrasp-test-pki-" + std::to_string(::getuid()));
    if (std::filesystem::exists(shared / "allowlist.txt")) return shared.string();
    const auto mine = tmp / ("edgegrasp-test-pki-new-" + std::to_string(::getpid()));
    std::filesystem::remove_all(mine);
    const std::string cmd = std::string(EDGEGRASP_SOURCE_DIR) + "/scripts/make-certs.sh " +
                            mine.string() + " --other-ca robot-1 robot-2 intruder > /dev/null";
    if (std::system(cmd.c_str()) != 0) throw std::runtime_error("make-certs.sh failed: " + cmd);
    std::error_code ec;
    std::filesystem::rename(mine, shared, ec);
    if (ec) std::filesystem::remove_all(mine);  // another test won the race: use its PKI
    return shared.string();
  }();
  return dir;
}

}  // namespace edgegrasp::test_support
