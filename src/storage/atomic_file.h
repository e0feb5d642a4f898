// Files that a kill, a full disk or an error cannot leave half written: the
// text goes to a temporary file in the same folder ("<path>.tmp.<pid>"), is
// flushed and fsync'ed, then renamed over `path` (atomic on POSIX file
// systems). Until then `path` keeps what it held before, or stays absent.
// The temporary file of a writer killed with SIGKILL is removed by the next
// writer of the same path (RemoveStaleTemporaries).
#pragma once

#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>

namespace hindsight {

/// A file written in pieces that appears whole or not at all. Write to
/// stream(), then Commit(); an object destroyed without Commit() (an
/// exception on the way) removes its temporary file and leaves `path` alone.
/// A write that fails (a full disk) throws IoError "<path>: cannot write
/// (<reason>)" from the stream operation itself. (After a kill -9 the
/// temporary file remains, `path` intact, until the next writer of `path`
/// removes it.)
class AtomicFileWriter {
 public:
  /// Removes the temporaries killed writers of `path` left
  /// (RemoveStaleTemporaries), then opens its own; throws IoError naming
  /// `path` when it cannot.
  explicit AtomicFileWriter(std::string path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  std::ostream& stream();
  /// Writes what is buffered, fsyncs and renames the file into place;
  /// throws IoError naming `path` when any of it fails. Once only.
  void Commit();

 private:
  class Buffer;
  std::unique_ptr<Buffer> buffer_;
};

/// Writes `text` to `path` atomically (an AtomicFileWriter). Throws IoError
/// naming the path when it cannot be written or renamed.
void WriteFileAtomically(const std::string& path, std::string_view text);

/// Writes what `write` puts on the stream to `path` atomically: the text
/// outputs that are made piece by piece (one line per scene), without holding
/// them whole. An exception from `write` leaves `path` as it was. Throws
/// IoError naming the path when it cannot be written or renamed.
void WriteFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

/// Removes the temporary files "<path>.tmp.<pid>" of writers of `path` that
/// no longer run (no process <pid>: killed before their rename), e.g. the
/// one a `kill -9` left; those of running writers (another process writing
/// the same path now) and of this process stay. Returns how many it removed.
/// Never throws: what cannot be listed or removed stays. (A writer in another
/// PID namespace sharing the folder would look dead.)
int RemoveStaleTemporaries(const std::string& path);

/// The whole content of `path`. Throws IoError naming the path when it
/// cannot be read.
std::string ReadWholeFile(const std::string& path);

}  // namespace hindsight
