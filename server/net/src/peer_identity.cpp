#include "edgegrasp/server/net/peer_identity.hpp"

#include <openssl/x509.h>

#include <algorithm>

namespace edgegrasp::server::net {

bool valid_device_id(std::string_view id) {
  if (id.empty() || id.size() > 64) return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-';
  });
}

std::optional<std::string> certificate_identity(const X509* cert) {
  if (cert == nullptr) return std::nullopt;
  const X509_NAME* subject = X509_get_subject_name(cert);
  const int first = X509_NAME_get_index_by_NID(subject, NID_commonName, -1);
  if (first < 0) return std::nullopt;
  if (X509_NAME_get_index_by_NID(subject, NID_commonName, first) >= 0) return std::nullopt;
  const ASN1_STRING* data = X509_NAME_ENTRY_get_data(X509_NAME_get_entry(subject, first));
  unsigned char* utf8 = nullptr;
  const int length = ASN1_STRING_to_UTF8(&utf8, data);
  if (length < 0) return std::nullopt;
  // The length comes from the ASN.1 object, so an embedded NUL stays in the string and fails
  // valid_device_id below instead of truncating "robot-1\0evil" to "robot-1".
  std::string id(reinterpret_cast<const char*>(utf8), static_cast<std::size_t>(length));
  OPENSSL_free(utf8);
  if (!valid_device_id(id)) return std::nullopt;
  return id;
}

std::optional<std::string> peer_identity(const SSL* ssl) {
  if (ssl == nullptr) return std::nullopt;
  if (SSL_get_verify_result(ssl) != X509_V_OK) return std::nullopt;
  return certificate_identity(SSL_get0_peer_certificate(ssl));
}

}  // namespace edgegrasp::server::net
