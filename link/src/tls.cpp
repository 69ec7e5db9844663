#include "edgegrasp/link/tls.hpp"

#include "edgegrasp/tls/context.hpp"

namespace edgegrasp::link {
namespace ssl = boost::asio::ssl;

ssl::context make_client_tls_context(const TlsFiles& files) {
  auto ctx = tls::make_context(ssl::context::tls_client,
                               {files.ca_file, files.cert_file, files.key_file, files.keylog_file},
                               "device");
  ctx.set_verify_mode(ssl::verify_peer);
  return ctx;
}

}  // namespace edgegrasp::link
