#include "edgegrasp/tls/context.hpp"

#include <openssl/ssl.h>

#include <stdexcept>

#include "edgegrasp/tls/keylog.hpp"

namespace edgegrasp::tls {
namespace ssl = boost::asio::ssl;

ssl::context make_context(ssl::context::method method, const Identity& identity,
                          const std::string& role) {
  ssl::context ctx(method);
  SSL_CTX* native = ctx.native_handle();
  if (SSL_CTX_set_min_proto_version(native, TLS1_3_VERSION) != 1 ||
      SSL_CTX_set_max_proto_version(native, TLS1_3_VERSION) != 1) {
    throw std::runtime_error("OpenSSL refused to pin TLS 1.3");
  }
  ctx.set_options(ssl::context::no_compression);
  boost::system::error_code ec;
  if (ctx.load_verify_file(identity.ca_file, ec); ec) {
    throw std::runtime_error("TLS CA file '" + identity.ca_file + "': " + ec.message());
  }
  if (ctx.use_certificate_chain_file(identity.cert_file, ec); ec) {
    throw std::runtime_error("TLS " + role + " certificate '" + identity.cert_file +
                             "': " + ec.message());
  }
  if (ctx.use_private_key_file(identity.key_file, ssl::context::pem, ec); ec) {
    throw std::runtime_error("TLS " + role + " key '" + identity.key_file + "': " + ec.message());
  }
  if (SSL_CTX_check_private_key(native) != 1) {
    throw std::runtime_error("TLS " + role + " key '" + identity.key_file + "' does not match '" +
                             identity.cert_file + "'");
  }
  if (!identity.keylog_file.empty()) enable_keylog(ctx, identity.keylog_file);
  return ctx;
}

}  // namespace edgegrasp::tls
