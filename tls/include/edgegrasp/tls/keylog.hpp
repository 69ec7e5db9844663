#pragma once
// The key log: every TLS session of a context appends its secrets to a file in the NSS key log
// format (the SSLKEYLOGFILE format Wireshark reads as tls.keylog_file), so a capture of that
// traffic can be decrypted. For debugging only: whoever has the file reads the traffic. Off
// unless a path is given; the programs that offer it say so loudly in their log.
#include <boost/asio/ssl/context.hpp>
#include <string>

namespace edgegrasp::tls {

// Opens `path` for appending (mode 0600) and installs the callback. Throws std::runtime_error
// when the file cannot be opened. The file stays open for the context's lifetime.
void enable_keylog(boost::asio::ssl::context& ctx, const std::string& path);

}  // namespace edgegrasp::tls
