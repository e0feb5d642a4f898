#include "storage/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "core/error.h"

namespace hindsight {

// The stream's buffer writes to the temporary file's descriptor itself, so
// that a failing write reports its own errno (ENOSPC) and the path.
class AtomicFileWriter::Buffer : public std::streambuf {
 public:
  explicit Buffer(std::string path)
      : path_(std::move(path)), tmp_(path_ + ".tmp." + std::to_string(::getpid())) {
    RemoveStaleTemporaries(path_);
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) ThrowIo("{}: cannot write ({})", path_, std::strerror(errno));
    setp(data_, data_ + sizeof data_);
    stream_.exceptions(std::ios::badbit);  // rethrows our IoError from a failed write
  }
  ~Buffer() override {
    if (fd_ >= 0) ::close(fd_);
    if (!committed_) ::unlink(tmp_.c_str());
  }

  std::ostream& stream() { return stream_; }

  void Commit() {
    if (committed_ || fd_ < 0) ThrowIo("{}: written already", path_);
    Drain();
    const int fd = std::exchange(fd_, -1);
    // The data on disk before the rename makes it visible.
    if (::fsync(fd) != 0) {
      const int err = errno;
      ::close(fd);
      ThrowIo("{}: cannot write ({})", path_, std::strerror(err));
    }
    if (::close(fd) != 0) ThrowIo("{}: cannot write ({})", path_, std::strerror(errno));
    if (std::rename(tmp_.c_str(), path_.c_str()) != 0)
      ThrowIo("{}: cannot rename the written file into place ({})", path_, std::strerror(errno));
    committed_ = true;
  }

 private:
  int overflow(int c) override {
    Drain();
    if (c == traits_type::eof()) return traits_type::not_eof(c);
    *pptr() = traits_type::to_char_type(c);
    pbump(1);
    return c;
  }
  int sync() override {
    Drain();
    return 0;
  }
  void Drain() {
    if (fd_ < 0) ThrowIo("{}: written already", path_);
    const char* p = pbase();
    while (p < pptr()) {
      const ssize_t n = ::write(fd_, p, static_cast<std::size_t>(pptr() - p));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) ThrowIo("{}: cannot write ({})", path_, std::strerror(n < 0 ? errno : EIO));
      p += n;
    }
    setp(data_, data_ + sizeof data_);
  }

  std::string path_, tmp_;
  int fd_ = -1;
  bool committed_ = false;
  char data_[1 << 16];
  std::ostream stream_{this};
};

AtomicFileWriter::AtomicFileWriter(std::string path)
    : buffer_(std::make_unique<Buffer>(std::move(path))) {}
AtomicFileWriter::~AtomicFileWriter() = default;
std::ostream& AtomicFileWriter::stream() { return buffer_->stream(); }
void AtomicFileWriter::Commit() { buffer_->Commit(); }

void WriteFileAtomically(const std::string& path, std::string_view text) {
  AtomicFileWriter out(path);
  out.stream().write(text.data(), static_cast<std::streamsize>(text.size()));
  out.Commit();
}

void WriteFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  AtomicFileWriter out(path);
  write(out.stream());
  out.Commit();
}

int RemoveStaleTemporaries(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  const std::string prefix = p.filename().string() + ".tmp.";
  std::vector<fs::path> stale;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(digits));
    if (pid <= 0 || pid == ::getpid()) continue;
    // ESRCH: no such process. EPERM means it runs (as another user).
    if (::kill(pid, 0) == 0 || errno != ESRCH) continue;
    stale.push_back(it->path());
  }
  int removed = 0;
  for (const fs::path& f : stale) removed += fs::remove(f, ec) ? 1 : 0;
  return removed;
}

std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowIo("{}: cannot read", path);
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) ThrowIo("{}: cannot read", path);
  return s.str();
}

}  // namespace hindsight
