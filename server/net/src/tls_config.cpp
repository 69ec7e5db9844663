#include "edgegrasp/server/net/tls_config.hpp"

#include <openssl/ssl.h>

#include <stdexcept>

namespace edgegrasp::server::net {
namespace ssl = boost::asio::ssl;

namespace {

void load_common(ssl::context& ctx, const TlsFiles& files) {
  // Pinning both ends of the version range is what "TLS 1.3 only" means to OpenSSL; a 1.2 client
  // then fails the handshake with "unsupported protocol" instead of negotiating down.
  if (SSL_CTX_set_min_proto_version(ctx.native_handle(), TLS1_3_VERSION) != 1 ||
      SSL_CTX_set_max_proto_version(ctx.native_handle(), TLS1_3_VERSION) != 1) {
    throw std::runtime_error("OpenSSL refused to pin TLS 1.3");
  }
  ctx.set_options(ssl::context::no_compression);
  auto load = [](const std::string& what, const std::string& path, auto&& fn) {
    boost::system::error_code ec;
    fn(path, ec);
    if (ec) throw std::runtime_error("TLS " + what + " '" + path + "': " + ec.message());
  };
  load("CA file", files.ca_file,
       [&](const std::string& p, boost::system::error_code& ec) { ctx.load_verify_file(p, ec); });
  load("certificate", files.cert_file, [&](const std::string& p, boost::system::error_code& ec) {
    ctx.use_certificate_chain_file(p, ec);
  });
  load("private key", files.key_file, [&](const std::string& p, boost::system::error_code& ec) {
    ctx.use_private_key_file(p, ssl::context::pem, ec);
  });
  if (SSL_CTX_check_private_key(ctx.native_handle()) != 1) {
    throw std::runtime_error("TLS private key '" + files.key_file + "' does not match '" +
                             files.cert_file + "'");
  }
}

}  // namespace

ssl::context make_server_tls_context(const TlsFiles& files) {
  ssl::context ctx(ssl::context::tls_server);
  load_common(ctx, files);
  ctx.set_verify_mode(ssl::verify_peer | ssl::verify_fail_if_no_peer_cert);
  // Only the deployment CA may sign device certificates: the server sends it as the acceptable
  // issuer list, and chains are limited to CA -> leaf (depth 1).
  SSL_CTX_set_verify_depth(ctx.native_handle(), 1);
  SSL_CTX_set_client_CA_list(ctx.native_handle(), SSL_load_client_CA_file(files.ca_file.c_str()));
  return ctx;
}

}  // namespace edgegrasp::server::net
