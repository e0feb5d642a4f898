#include "core/zip_check.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <vector>

#include "core/error.h"

namespace hindsight {
namespace {

// Record signatures and fixed sizes (APPNOTE.TXT 6.3: 4.3.7, 4.3.12, 4.3.14,
// 4.3.15, 4.3.16).
constexpr std::uint32_t kLocalSignature = 0x04034b50;
constexpr std::uint32_t kCentralSignature = 0x02014b50;
constexpr std::uint32_t kEndSignature = 0x06054b50;
constexpr std::uint32_t kZip64EndSignature = 0x06064b50;
constexpr std::uint32_t kZip64LocatorSignature = 0x07064b50;
constexpr std::uint64_t kLocalSize = 30;
constexpr std::uint64_t kCentralSize = 46;
constexpr std::uint64_t kEndSize = 22;
constexpr std::uint64_t kZip64EndSize = 56;
constexpr std::uint64_t kZip64LocatorSize = 20;
constexpr std::uint64_t kMaxCommentBytes = 0xFFFF;
constexpr std::uint16_t kZip64ExtraId = 0x0001;
constexpr std::uint16_t kSaturated16 = 0xFFFF;
constexpr std::uint32_t kSaturated32 = 0xFFFFFFFF;
// General-purpose flags: bit 3, CRC and sizes in a data descriptor after the
// data (the local header may hold zeros); bits the reader cannot handle:
// 0 encrypted, 5 compressed patched data, 6 strong encryption, 13 masked
// local header.
constexpr std::uint16_t kDataDescriptorFlag = 1u << 3;
constexpr std::uint16_t kUnsupportedFlags = (1u << 0) | (1u << 5) | (1u << 6) | (1u << 13);
constexpr std::size_t kMaxNameShown = 80;
// The methods PyTorch writes: its tensors and pickles stored, its TorchScript
// code deflated (when that is smaller).
constexpr std::uint16_t kStored = 0, kDeflated = 8;
// No deflate stream inflates more than 1032-fold (a 258-byte match in 2
// bits); a larger claimed size is refused before any inflating.
constexpr std::uint64_t kMaxDeflateRatio = 1032;

constexpr std::array<std::uint32_t, 256> MakeCrcTable() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) != 0 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = MakeCrcTable();

// Little-endian fields; the caller has checked that they lie inside `b`.
std::uint16_t U16(std::string_view b, std::uint64_t at) {
  return static_cast<std::uint16_t>(static_cast<unsigned char>(b[at]) |
                                    static_cast<unsigned char>(b[at + 1]) << 8);
}
std::uint32_t U32(std::string_view b, std::uint64_t at) {
  return static_cast<std::uint32_t>(U16(b, at)) | static_cast<std::uint32_t>(U16(b, at + 2)) << 16;
}
std::uint64_t U64(std::string_view b, std::uint64_t at) {
  return static_cast<std::uint64_t>(U32(b, at)) | static_cast<std::uint64_t>(U32(b, at + 4)) << 32;
}

// An entry name from the file, printable on one line: `"name"` with '"',
// '\\', control and non-ASCII bytes as \xNN, cut after kMaxNameShown bytes.
std::string Quoted(std::string_view name) {
  std::string out = "\"";
  for (std::size_t i = 0; i < name.size() && i < kMaxNameShown; ++i) {
    const auto c = static_cast<unsigned char>(name[i]);
    if (c >= 0x20 && c < 0x7F && c != '"' && c != '\\')
      out += static_cast<char>(c);
    else
      out += fmt::format("\\x{:02x}", c);
  }
  out += name.size() > kMaxNameShown ? "\"..." : "\"";
  return out;
}

// Streaming inflate (RFC 1951) of a deflated entry, after Mark Adler's puff:
// the output is never stored whole, only run through the CRC-32 and counted,
// with the 32 KiB window back-references need. Canonical Huffman codes are
// decoded a bit at a time (the deflated entries of a model file are its few
// KiB of TorchScript code).
class Inflater {
 public:
  // `limit`: the size the entry says it inflates to; more output is an error.
  Inflater(std::string_view in, std::uint64_t limit) : in_(in), limit_(limit) {}

  // Inflates the whole stream; false with why() set when it is not a valid
  // deflate stream that ends in its last byte and yields at most `limit` bytes.
  bool Run() {
    bool last = false;
    while (!last) {
      std::uint32_t header = 0;
      if (!Bits(3, &header)) return false;
      last = (header & 1u) != 0;
      const std::uint32_t type = header >> 1;
      const bool ok = type == 0   ? Stored()
                      : type == 1 ? Fixed()
                      : type == 2 ? Dynamic()
                                  : Error("a deflate block of the reserved type 3");
      if (!ok) return false;
    }
    if (pos_ != in_.size())
      return Error(fmt::format("the deflate stream ends {} bytes before the entry's end",
                               in_.size() - pos_));
    return true;
  }
  std::uint64_t size() const { return count_; }
  std::uint32_t crc() const { return crc_ ^ 0xFFFFFFFFu; }
  const std::string& why() const { return why_; }

 private:
  static constexpr int kMaxBits = 15;
  static constexpr int kMaxLengthCodes = 286, kMaxDistanceCodes = 30, kFixedLengthCodes = 288;
  struct Huffman {
    std::array<std::int16_t, kMaxBits + 1> count{};        // codes of each length
    std::array<std::int16_t, kFixedLengthCodes> symbol{};  // by code
  };

  bool Error(std::string why) {
    why_ = std::move(why);
    return false;
  }
  bool Bits(int need, std::uint32_t* out) {
    while (bit_count_ < need) {
      if (pos_ == in_.size()) return Error("the deflate stream is cut short");
      bit_buffer_ |= static_cast<std::uint32_t>(static_cast<unsigned char>(in_[pos_++]))
                     << bit_count_;
      bit_count_ += 8;
    }
    *out = bit_buffer_ & ((1u << need) - 1u);
    bit_buffer_ >>= need;
    bit_count_ -= need;
    return true;
  }
  bool Put(unsigned char byte) {
    if (count_ == limit_)
      return Error(fmt::format("it inflates to more than its recorded {} bytes", limit_));
    window_[count_ & (window_.size() - 1)] = byte;
    crc_ = kCrcTable[(crc_ ^ byte) & 0xFFu] ^ (crc_ >> 8);
    ++count_;
    return true;
  }

  bool Stored() {
    bit_buffer_ = 0;  // to the byte boundary
    bit_count_ = 0;
    if (in_.size() - pos_ < 4) return Error("the deflate stream is cut short");
    const std::uint32_t len = U16(in_, pos_), nlen = U16(in_, pos_ + 2);
    pos_ += 4;
    if (len != (~nlen & 0xFFFFu)) return Error("a stored deflate block's length check fails");
    if (in_.size() - pos_ < len) return Error("the deflate stream is cut short");
    for (std::uint32_t i = 0; i < len; ++i)
      if (!Put(static_cast<unsigned char>(in_[pos_ + i]))) return false;
    pos_ += len;
    return true;
  }

  // Builds a canonical code from code lengths; returns 0 for a complete code,
  // > 0 for an incomplete one, < 0 for an over-subscribed one.
  static int Build(const std::int16_t* lengths, int n, Huffman* h) {
    h->count.fill(0);
    for (int s = 0; s < n; ++s) ++h->count[lengths[s]];
    if (h->count[0] == n) return 0;  // no codes: decoding any symbol fails
    int left = 1;
    for (int len = 1; len <= kMaxBits; ++len) {
      left <<= 1;
      left -= h->count[len];
      if (left < 0) return left;
    }
    std::array<std::int16_t, kMaxBits + 1> offsets{};
    for (int len = 1; len < kMaxBits; ++len)
      offsets[len + 1] = static_cast<std::int16_t>(offsets[len] + h->count[len]);
    for (int s = 0; s < n; ++s)
      if (lengths[s] != 0) h->symbol[offsets[lengths[s]]++] = static_cast<std::int16_t>(s);
    return left;
  }

  bool Decode(const Huffman& h, int* symbol) {
    int code = 0, first = 0, index = 0;
    for (int len = 1; len <= kMaxBits; ++len) {
      std::uint32_t bit = 0;
      if (!Bits(1, &bit)) return false;
      code |= static_cast<int>(bit);
      const int count = h.count[len];
      if (code - count < first) {
        *symbol = h.symbol[index + (code - first)];
        return true;
      }
      index += count;
      first = (first + count) << 1;
      code <<= 1;
    }
    return Error("an invalid Huffman code in the deflate stream");
  }

  bool Codes(const Huffman& lengths, const Huffman& distances) {
    static constexpr std::array<std::uint16_t, 29> kLengthBase = {
        3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
        31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
    static constexpr std::array<std::uint8_t, 29> kLengthExtra = {
        0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
    static constexpr std::array<std::uint16_t, 30> kDistanceBase = {
        1,   2,   3,   4,   5,   7,    9,    13,   17,   25,   33,   49,   65,    97,    129,
        193, 257, 385, 513, 769, 1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
    static constexpr std::array<std::uint8_t, 30> kDistanceExtra = {
        0, 0, 0, 0, 1, 1, 2, 2,  3,  3,  4,  4,  5,  5,  6,
        6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};
    for (;;) {
      int symbol = 0;
      if (!Decode(lengths, &symbol)) return false;
      if (symbol < 256) {
        if (!Put(static_cast<unsigned char>(symbol))) return false;
        continue;
      }
      if (symbol == 256) return true;  // end of block
      symbol -= 257;
      if (symbol >= 29) return Error("an invalid length code in the deflate stream");
      std::uint32_t extra = 0;
      if (!Bits(kLengthExtra[symbol], &extra)) return false;
      const std::uint32_t length = kLengthBase[symbol] + extra;
      if (!Decode(distances, &symbol)) return false;
      if (symbol >= 30) return Error("an invalid distance code in the deflate stream");
      if (!Bits(kDistanceExtra[symbol], &extra)) return false;
      const std::uint64_t distance = kDistanceBase[symbol] + extra;
      if (distance > count_) return Error("a deflate back-reference before the entry's start");
      for (std::uint32_t i = 0; i < length; ++i)
        if (!Put(window_[(count_ - distance) & (window_.size() - 1)])) return false;
    }
  }

  bool Fixed() {
    if (!fixed_built_) {
      std::array<std::int16_t, kFixedLengthCodes> lengths{};
      for (int s = 0; s < kFixedLengthCodes; ++s)
        lengths[s] = s < 144 ? 8 : s < 256 ? 9 : s < 280 ? 7 : 8;
      Build(lengths.data(), kFixedLengthCodes, &fixed_lengths_);
      lengths.fill(5);
      Build(lengths.data(), kMaxDistanceCodes, &fixed_distances_);
      fixed_built_ = true;
    }
    return Codes(fixed_lengths_, fixed_distances_);
  }

  bool Dynamic() {
    static constexpr std::array<std::uint8_t, 19> kOrder = {16, 17, 18, 0, 8,  7, 9,  6, 10, 5,
                                                            11, 4,  12, 3, 13, 2, 14, 1, 15};
    std::uint32_t nlen = 0, ndist = 0, ncode = 0;
    if (!Bits(5, &nlen) || !Bits(5, &ndist) || !Bits(4, &ncode)) return false;
    nlen += 257, ndist += 1, ncode += 4;
    if (nlen > kMaxLengthCodes || ndist > kMaxDistanceCodes)
      return Error("a dynamic deflate block with too many codes");
    std::array<std::int16_t, kMaxLengthCodes + kMaxDistanceCodes> lengths{};
    for (std::uint32_t i = 0; i < ncode; ++i) {
      std::uint32_t len = 0;
      if (!Bits(3, &len)) return false;
      lengths[kOrder[i]] = static_cast<std::int16_t>(len);
    }
    Huffman code_lengths, lengths_code, distances_code;
    if (Build(lengths.data(), 19, &code_lengths) != 0)
      return Error("an incomplete code-length code in the deflate stream");
    std::uint32_t index = 0;
    while (index < nlen + ndist) {
      int symbol = 0;
      if (!Decode(code_lengths, &symbol)) return false;
      if (symbol < 16) {
        lengths[index++] = static_cast<std::int16_t>(symbol);
        continue;
      }
      std::int16_t value = 0;
      std::uint32_t repeat = 0;
      if (symbol == 16) {
        if (index == 0) return Error("a repeated code length with none before it");
        value = lengths[index - 1];
        if (!Bits(2, &repeat)) return false;
        repeat += 3;
      } else if (symbol == 17) {
        if (!Bits(3, &repeat)) return false;
        repeat += 3;
      } else {
        if (!Bits(7, &repeat)) return false;
        repeat += 11;
      }
      if (index + repeat > nlen + ndist)
        return Error("code lengths past the deflate block's codes");
      while (repeat-- > 0) lengths[index++] = value;
    }
    if (lengths[256] == 0) return Error("a deflate block without an end-of-block code");
    // Incomplete codes only of a single length-1 code (RFC 1951 3.2.7).
    int left = Build(lengths.data(), static_cast<int>(nlen), &lengths_code);
    if (left < 0 ||
        (left > 0 && static_cast<int>(nlen) != lengths_code.count[0] + lengths_code.count[1]))
      return Error("an invalid literal/length code in the deflate stream");
    left = Build(lengths.data() + nlen, static_cast<int>(ndist), &distances_code);
    if (left < 0 ||
        (left > 0 && static_cast<int>(ndist) != distances_code.count[0] + distances_code.count[1]))
      return Error("an invalid distance code in the deflate stream");
    return Codes(lengths_code, distances_code);
  }

  std::string_view in_;
  std::uint64_t limit_;
  std::size_t pos_ = 0;
  std::uint32_t bit_buffer_ = 0;
  int bit_count_ = 0;
  std::uint64_t count_ = 0;
  std::uint32_t crc_ = 0xFFFFFFFFu;
  std::array<unsigned char, 32768> window_{};
  std::string why_;
  bool fixed_built_ = false;
  Huffman fixed_lengths_, fixed_distances_;
};

// One entry as the central directory describes it.
struct Entry {
  std::string_view name;
  std::uint32_t crc = 0;
  std::uint64_t header_offset = 0;  // its local header
  std::uint64_t data_offset = 0;
  std::uint16_t method = 0;      // kStored or kDeflated
  std::uint64_t compressed = 0;  // bytes at data_offset
  std::uint64_t size = 0;        // bytes once inflated
};

class Checker {
 public:
  Checker(std::string_view bytes, const std::string& source, const std::string& what)
      : b_(bytes), source_(source), what_(what) {}

  void Run() {
    const std::uint64_t end = FindEnd();
    std::uint64_t entries_on_disk = U16(b_, end + 8), entries = U16(b_, end + 10);
    std::uint64_t cd_size = U32(b_, end + 12), cd_offset = U32(b_, end + 16);
    if (U16(b_, end + 4) != 0 || U16(b_, end + 6) != 0) Fail("a multi-disk archive");
    std::uint64_t cd_end = end;  // where the central directory must end
    if (end >= kZip64LocatorSize && U32(b_, end - kZip64LocatorSize) == kZip64LocatorSignature) {
      const std::uint64_t locator = end - kZip64LocatorSize;
      if (U32(b_, locator + 4) != 0 || U32(b_, locator + 16) != 1)
        Fail("the ZIP64 locator describes a multi-disk archive");
      const std::uint64_t record = U64(b_, locator + 8);
      if (locator < kZip64EndSize || record > locator - kZip64EndSize)
        Fail(fmt::format("the ZIP64 locator points to offset {}, outside the file", record));
      if (U32(b_, record) != kZip64EndSignature)
        Fail(fmt::format("no ZIP64 end-of-central-directory record at offset {}", record));
      if (U64(b_, record + 4) != locator - record - 12)
        Fail(
            fmt::format("the ZIP64 end-of-central-directory record at offset {} says {} bytes, "
                        "the locator after it leaves {}",
                        record, U64(b_, record + 4), locator - record - 12));
      if (U32(b_, record + 16) != 0 || U32(b_, record + 20) != 0)
        Fail("the ZIP64 record describes a multi-disk archive");
      const auto agree = [&](std::uint64_t classic, std::uint64_t saturated, std::uint64_t zip64,
                             const char* field) {
        if (classic != saturated && classic != zip64)
          Fail(fmt::format("{}: {} in the end-of-central-directory record, {} in the ZIP64 one",
                           field, classic, zip64));
        return zip64;
      };
      entries_on_disk =
          agree(entries_on_disk, kSaturated16, U64(b_, record + 24), "entries on this disk");
      entries = agree(entries, kSaturated16, U64(b_, record + 32), "entries");
      cd_size = agree(cd_size, kSaturated32, U64(b_, record + 40), "central directory size");
      cd_offset = agree(cd_offset, kSaturated32, U64(b_, record + 48), "central directory offset");
      cd_end = record;
    }
    if (entries_on_disk != entries)
      Fail(fmt::format("{} entries on this disk, {} in all", entries_on_disk, entries));
    if (entries == 0) Fail("the archive has no entries");
    if (cd_offset > cd_end || cd_size != cd_end - cd_offset)
      Fail(fmt::format(
          "the central directory (offset {}, {} bytes) does not end where the end records start "
          "(offset {})",
          cd_offset, cd_size, cd_end));
    if (entries > cd_size / kCentralSize)
      Fail(fmt::format("{} entries do not fit in a central directory of {} bytes", entries,
                       cd_size));
    ReadCentralDirectory(cd_offset, cd_end, entries);
    CheckLayout();
    for (const Entry& e : entries_) CheckData(e);
  }

 private:
  [[noreturn]] void Fail(const std::string& reason) const {
    ThrowInvalid("{}: not a {} (damaged: {})", source_, what_, reason);
  }

  void CheckData(const Entry& e) const {
    const std::string_view data = b_.substr(e.data_offset, e.compressed);
    std::uint32_t crc = 0;
    if (e.method == kStored) {
      crc = Crc32(data);
    } else {
      Inflater inflater(data, e.size);
      if (!inflater.Run())
        Fail(fmt::format("entry {} does not inflate: {}", Quoted(e.name), inflater.why()));
      if (inflater.size() != e.size)
        Fail(fmt::format("entry {} inflates to {} bytes, its recorded size is {}", Quoted(e.name),
                         inflater.size(), e.size));
      crc = inflater.crc();
    }
    if (crc != e.crc) Fail(fmt::format("entry {} fails its CRC-32 check", Quoted(e.name)));
  }

  // The offset of the end-of-central-directory record: the last signature
  // whose comment ends the file.
  std::uint64_t FindEnd() const {
    const std::uint64_t n = b_.size();
    if (n >= kEndSize) {
      const std::uint64_t lowest =
          n - kEndSize > kMaxCommentBytes ? n - kEndSize - kMaxCommentBytes : 0;
      for (std::uint64_t p = n - kEndSize;; --p) {
        if (U32(b_, p) == kEndSignature && p + kEndSize + U16(b_, p + 20) == n) return p;
        if (p == lowest) break;
      }
    }
    Fail(fmt::format(
        "no zip end-of-central-directory record in its {} bytes: truncated, or not a PyTorch file",
        n));
  }

  void ReadCentralDirectory(std::uint64_t cd_offset, std::uint64_t cd_end, std::uint64_t entries) {
    entries_.reserve(entries);  // <= cd_size / 46, so bounded by the file
    std::uint64_t p = cd_offset;
    for (std::uint64_t i = 0; i < entries; ++i) {
      if (cd_end - p < kCentralSize || U32(b_, p) != kCentralSignature)
        Fail(fmt::format("central directory entry {} of {} (offset {}) is not one", i, entries, p));
      const std::uint16_t flags = U16(b_, p + 8), method = U16(b_, p + 10);
      const std::uint32_t crc = U32(b_, p + 16);
      std::uint64_t compressed = U32(b_, p + 20), uncompressed = U32(b_, p + 24);
      const std::uint64_t name_len = U16(b_, p + 28), extra_len = U16(b_, p + 30),
                          comment_len = U16(b_, p + 32);
      const std::uint16_t disk = U16(b_, p + 34);
      std::uint64_t offset = U32(b_, p + 42);
      if (cd_end - p - kCentralSize < name_len + extra_len + comment_len)
        Fail(fmt::format("central directory entry {} of {} runs past the central directory", i,
                         entries));
      Entry e;
      e.name = b_.substr(p + kCentralSize, name_len);
      e.crc = crc;
      const std::string_view extra = b_.substr(p + kCentralSize + name_len, extra_len);
      if (uncompressed == kSaturated32 || compressed == kSaturated32 || offset == kSaturated32)
        ReadZip64Extra(e.name, extra, &uncompressed, &compressed, &offset);
      if ((flags & kUnsupportedFlags) != 0)
        Fail(fmt::format("entry {} is encrypted or patched (flags 0x{:04x})", Quoted(e.name),
                         flags));
      if (method != kStored && method != kDeflated)
        Fail(fmt::format(
            "entry {} is compressed with method {}; PyTorch stores (0) or deflates (8) its entries",
            Quoted(e.name), method));
      if (method == kStored && compressed != uncompressed)
        Fail(fmt::format("entry {} is stored but its compressed size {} differs from its size {}",
                         Quoted(e.name), compressed, uncompressed));
      if (method == kDeflated && uncompressed / kMaxDeflateRatio > compressed)
        Fail(fmt::format("entry {} claims to inflate {} bytes to {}, beyond any deflate stream",
                         Quoted(e.name), compressed, uncompressed));
      if (disk != 0) Fail(fmt::format("entry {} is on disk {}", Quoted(e.name), disk));
      e.header_offset = offset;
      e.method = method;
      e.compressed = compressed;
      e.size = uncompressed;
      ReadLocalHeader(cd_offset, flags, &e);
      entries_.push_back(e);
      p += kCentralSize + name_len + extra_len + comment_len;
    }
    if (p != cd_end)
      Fail(fmt::format("the central directory holds {} bytes after its {} entries", cd_end - p,
                       entries));
  }

  // Replaces the saturated fields by those of the ZIP64 extended
  // information extra field (APPNOTE 4.5.3: in this order, only those
  // saturated).
  void ReadZip64Extra(std::string_view name, std::string_view extra, std::uint64_t* uncompressed,
                      std::uint64_t* compressed, std::uint64_t* offset) const {
    std::uint64_t at = 0;
    while (extra.size() - at >= 4) {
      const std::uint16_t id = U16(extra, at);
      const std::uint64_t len = U16(extra, at + 2);
      if (extra.size() - at - 4 < len) break;
      if (id == kZip64ExtraId) {
        std::uint64_t q = at + 4;
        const std::uint64_t end = q + len;
        for (std::uint64_t* field : {uncompressed, compressed, offset}) {
          if (*field != kSaturated32) continue;
          if (end - q < 8)
            Fail(fmt::format("entry {}: its ZIP64 extra field is short", Quoted(name)));
          *field = U64(extra, q);
          q += 8;
        }
        return;
      }
      at += 4 + len;
    }
    Fail(fmt::format("entry {} has a saturated size or offset and no ZIP64 extra field",
                     Quoted(name)));
  }

  void ReadLocalHeader(std::uint64_t cd_offset, std::uint16_t flags, Entry* e) const {
    const std::uint64_t h = e->header_offset;
    if (h > cd_offset || cd_offset - h < kLocalSize)
      Fail(
          fmt::format("entry {}: its local header at offset {} is not before the central "
                      "directory (offset {})",
                      Quoted(e->name), h, cd_offset));
    if (U32(b_, h) != kLocalSignature)
      Fail(fmt::format("entry {}: no local header at offset {}", Quoted(e->name), h));
    if (U16(b_, h + 6) != flags)
      Fail(fmt::format(
          "entry {}: its local header has flags 0x{:04x}, the central directory 0x{:04x}",
          Quoted(e->name), U16(b_, h + 6), flags));
    if (U16(b_, h + 8) != e->method)
      Fail(fmt::format("entry {}: its local header says method {}, the central directory {}",
                       Quoted(e->name), U16(b_, h + 8), e->method));
    const std::uint64_t name_len = U16(b_, h + 26), extra_len = U16(b_, h + 28);
    if (cd_offset - h - kLocalSize < name_len + extra_len)
      Fail(fmt::format("entry {}: its local header runs into the central directory",
                       Quoted(e->name)));
    if (b_.substr(h + kLocalSize, name_len) != e->name)
      Fail(fmt::format("entry {}: its local header names {}", Quoted(e->name),
                       Quoted(b_.substr(h + kLocalSize, name_len))));
    // The CRC-32 and sizes: the central directory's, or zeros when they
    // follow the data (flag bit 3; some writers fill them in anyway), or
    // 0xFFFFFFFF for a size in a ZIP64 extra field.
    const std::uint32_t local_crc = U32(b_, h + 14), local_compressed = U32(b_, h + 18),
                        local_size = U32(b_, h + 22);
    const bool deferred = (flags & kDataDescriptorFlag) != 0;
    const auto fits = [&](std::uint64_t local, std::uint64_t central, bool saturable) {
      return local == central || (deferred && local == 0) || (saturable && local == kSaturated32);
    };
    if (!fits(local_crc, e->crc, false) || !fits(local_compressed, e->compressed, true) ||
        !fits(local_size, e->size, true))
      Fail(
          fmt::format("entry {}: its local header's CRC-32 or sizes differ from the central "
                      "directory's",
                      Quoted(e->name)));
    e->data_offset = h + kLocalSize + name_len + extra_len;
    if (cd_offset - e->data_offset < e->compressed)
      Fail(
          fmt::format("entry {}: its {} bytes at offset {} run past the central directory "
                      "(offset {})",
                      Quoted(e->name), e->compressed, e->data_offset, cd_offset));
  }

  // No two entries overlap or share a name.
  void CheckLayout() const {
    std::vector<const Entry*> by_offset;
    by_offset.reserve(entries_.size());
    for (const Entry& e : entries_) by_offset.push_back(&e);
    std::sort(by_offset.begin(), by_offset.end(),
              [](const Entry* a, const Entry* b) { return a->header_offset < b->header_offset; });
    for (std::size_t i = 1; i < by_offset.size(); ++i)
      if (by_offset[i]->header_offset <
          by_offset[i - 1]->data_offset + by_offset[i - 1]->compressed)
        Fail(fmt::format("entry {} overlaps entry {}", Quoted(by_offset[i]->name),
                         Quoted(by_offset[i - 1]->name)));
    std::sort(by_offset.begin(), by_offset.end(),
              [](const Entry* a, const Entry* b) { return a->name < b->name; });
    for (std::size_t i = 1; i < by_offset.size(); ++i)
      if (by_offset[i]->name == by_offset[i - 1]->name)
        Fail(fmt::format("two entries are named {}", Quoted(by_offset[i]->name)));
  }

  std::string_view b_;
  const std::string& source_;
  const std::string& what_;
  std::vector<Entry> entries_;
};

}  // namespace

std::uint32_t Crc32(std::string_view bytes) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (const char ch : bytes)
    c = kCrcTable[(c ^ static_cast<unsigned char>(ch)) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void CheckStoredZip(std::string_view bytes, const std::string& source, const std::string& what) {
  Checker(bytes, source, what).Run();
}

}  // namespace hindsight
