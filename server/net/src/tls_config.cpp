#include "edgegrasp/server/net/tls_config.hpp"

#include <openssl/ssl.h>

#include "edgegrasp/tls/context.hpp"

namespace edgegrasp::server::net {
namespace ssl = boost::asio::ssl;

ssl::context make_server_tls_context(const TlsFiles& files) {
  auto ctx = tls::make_context(ssl::context::tls_server,
                               {files.ca_file, files.cert_file, files.key_file, files.keylog_file},
                               "server");
  ctx.set_verify_mode(ssl::verify_peer | ssl::verify_fail_if_no_peer_cert);
  // Only the deployment CA may sign device certificates: the server sends it as the acceptable
  // issuer list, and chains are limited to CA -> leaf (depth 1).
  SSL_CTX_set_verify_depth(ctx.native_handle(), 1);
  SSL_CTX_set_client_CA_list(ctx.native_handle(), SSL_load_client_CA_file(files.ca_file.c_str()));
  return ctx;
}

}  // namespace edgegrasp::server::net
