#include "edgegrasp/link/tls.hpp"

#include <openssl/ssl.h>

#include <stdexcept>

namespace edgegrasp::link {
namespace ssl = boost::asio::ssl;

ssl::context make_client_tls_context(const TlsFiles& files) {
  ssl::context ctx(ssl::context::tls_client);
  SSL_CTX* native = ctx.native_handle();
  if (SSL_CTX_set_min_proto_version(native, TLS1_3_VERSION) != 1 ||
      SSL_CTX_set_max_proto_version(native, TLS1_3_VERSION) != 1) {
    throw std::runtime_error("OpenSSL refused to pin TLS 1.3");
  }
  ctx.set_options(ssl::context::no_compression);
  boost::system::error_code ec;
  if (ctx.load_verify_file(files.ca_file, ec); ec) {
    throw std::runtime_error("TLS CA file '" + files.ca_file + "': " + ec.message());
  }
  if (ctx.use_certificate_chain_file(files.cert_file, ec); ec) {
    throw std::runtime_error("TLS device certificate '" + files.cert_file + "': " + ec.message());
  }
  if (ctx.use_private_key_file(files.key_file, ssl::context::pem, ec); ec) {
    throw std::runtime_error("TLS device key '" + files.key_file + "': " + ec.message());
  }
  if (SSL_CTX_check_private_key(native) != 1) {
    throw std::runtime_error("TLS device key '" + files.key_file + "' does not match '" +
                             files.cert_file + "'");
  }
  ctx.set_verify_mode(ssl::verify_peer);
  return ctx;
}

}  // namespace edgegrasp::link
