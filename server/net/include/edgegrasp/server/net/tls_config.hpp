#pragma once
// TLS 1.3 contexts for the robots' port. Both sides authenticate: the server presents its
// certificate and requires a client certificate chaining to the deployment CA (mutual TLS).
#include <boost/asio/ssl/context.hpp>
#include <string>

namespace edgegrasp::server::net {

struct TlsFiles {
  std::string ca_file;    // the deployment CA (PEM) that signs device certificates
  std::string cert_file;  // own certificate chain (PEM)
  std::string key_file;   // own private key (PEM)
};

// TLS 1.3 only (min = max = 1.3), verify_peer + fail_if_no_peer_cert. Throws
// std::runtime_error naming the file when one cannot be loaded or the key does not match.
[[nodiscard]] boost::asio::ssl::context make_server_tls_context(const TlsFiles& files);

// The robot (and load generator) side: TLS 1.3 only, verifies the server against `ca_file` and
// `server_name` (DNS or IP SAN), presents its own certificate.
[[nodiscard]] boost::asio::ssl::context make_client_tls_context(const TlsFiles& files);

}  // namespace edgegrasp::server::net
