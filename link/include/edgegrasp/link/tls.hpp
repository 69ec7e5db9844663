#pragma once
// The robot's TLS 1.3 client context: it verifies the server against the deployment CA and a
// name, and presents the device's own certificate (the server requires it: mutual TLS).
#include <boost/asio/ssl/context.hpp>
#include <boost/asio/ssl/host_name_verification.hpp>
#include <string>

namespace edgegrasp::link {

struct TlsFiles {
  std::string ca_file;    // the deployment CA (PEM) that signed the server's certificate
  std::string cert_file;  // this device's certificate chain (PEM); its CN/SAN is the device id
  std::string key_file;   // this device's private key (PEM)
  // Empty: none. Else every session's secrets are appended here for Wireshark (debugging only:
  // whoever has the file reads the traffic; edgegrasp/tls/keylog.hpp).
  std::string keylog_file;
};

// TLS 1.3 only (min = max = 1.3, so a 1.2 server fails the handshake instead of negotiating
// down; edgegrasp::tls::make_context), verify_peer, no compression. Throws std::runtime_error
// naming the file that cannot be loaded, or the key that does not match the certificate.
[[nodiscard]] boost::asio::ssl::context make_client_tls_context(const TlsFiles& files);

// The server's certificate must name `server_name` (DNS or IP SAN); set on each new stream.
template <class Stream>
void verify_server_name(Stream& stream, const std::string& server_name) {
  stream.set_verify_callback(boost::asio::ssl::host_name_verification(server_name));
}

}  // namespace edgegrasp::link
