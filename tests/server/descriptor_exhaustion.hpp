#pragma once
// Test helper: runs this process out of descriptors. Lowers the soft RLIMIT_NOFILE to a little
// above the highest open descriptor, then opens /dev/null until EMFILE. release() (or the
// destructor) closes them and restores the limit. Make every socket the test needs before.
#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <stdexcept>
#include <vector>

namespace edgegrasp::test {

class DescriptorExhaustion {
 public:
  DescriptorExhaustion() {
    if (::getrlimit(RLIMIT_NOFILE, &original_) != 0) throw std::runtime_error("getrlimit");
    const int probe = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    if (probe < 0) throw std::runtime_error("open /dev/null");
    rlimit low = original_;
    low.rlim_cur = static_cast<rlim_t>(probe) + 8;
    ::close(probe);
    if (::setrlimit(RLIMIT_NOFILE, &low) != 0) throw std::runtime_error("setrlimit");
    for (;;) {
      const int fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
      if (fd < 0) break;
      fds_.push_back(fd);
      if (fds_.size() > 64) throw std::runtime_error("descriptor table did not fill");
    }
  }
  ~DescriptorExhaustion() { release(); }
  DescriptorExhaustion(const DescriptorExhaustion&) = delete;
  DescriptorExhaustion& operator=(const DescriptorExhaustion&) = delete;

  void release() {
    for (const int fd : fds_) ::close(fd);
    fds_.clear();
    if (!restored_) ::setrlimit(RLIMIT_NOFILE, &original_);
    restored_ = true;
  }

 private:
  rlimit original_{};
  std::vector<int> fds_;
  bool restored_ = false;
};

}  // namespace edgegrasp::test
