#include "edgegrasp/tls/keylog.hpp"

#include <fcntl.h>
#include <openssl/ssl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <stdexcept>

namespace edgegrasp::tls {
namespace {

// One open key log, owned by the context through its ex_data slot.
struct KeyLog {
  std::mutex mutex;
  std::FILE* file = nullptr;
};

void free_keylog(void*, void* ptr, CRYPTO_EX_DATA*, int, long, void*) {  // NOLINT(runtime/int)
  auto* log = static_cast<KeyLog*>(ptr);
  if (log == nullptr) return;
  if (log->file != nullptr) std::fclose(log->file);
  delete log;
}

int slot() {
  static const int index = SSL_CTX_get_ex_new_index(0, nullptr, nullptr, nullptr, &free_keylog);
  return index;
}

void write_line(const SSL* ssl, const char* line) {
  auto* log = static_cast<KeyLog*>(SSL_CTX_get_ex_data(SSL_get_SSL_CTX(ssl), slot()));
  if (log == nullptr || log->file == nullptr) return;
  const std::lock_guard lock(log->mutex);
  std::fprintf(log->file, "%s\n", line);
  std::fflush(log->file);
}

}  // namespace

void enable_keylog(boost::asio::ssl::context& ctx, const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0600);
  if (fd < 0) {
    throw std::runtime_error("TLS key log '" + path + "': " + std::strerror(errno));
  }
  auto* log = new KeyLog;
  log->file = ::fdopen(fd, "a");
  if (log->file == nullptr) {
    ::close(fd);
    delete log;
    throw std::runtime_error("TLS key log '" + path + "': fdopen failed");
  }
  SSL_CTX* native = ctx.native_handle();
  // Replacing an earlier log of the same context frees it (the slot's free callback runs only
  // at context destruction, so do it here).
  free_keylog(nullptr, SSL_CTX_get_ex_data(native, slot()), nullptr, 0, 0, nullptr);
  SSL_CTX_set_ex_data(native, slot(), log);
  SSL_CTX_set_keylog_callback(native, &write_line);
}

}  // namespace edgegrasp::tls
