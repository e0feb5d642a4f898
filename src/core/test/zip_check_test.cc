// CheckStoredZip on archives built by hand: a golden one-entry archive whose
// every byte is written out below (and that python3's zipfile reads), archives
// laid out the way PyTorch writes them (data descriptors, 64-byte aligned
// data, ZIP64 end records), and the committed tiny predictor checkpoint.
#include "core/zip_check.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/test/error_of.h"

namespace hindsight {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

std::string Check(const std::string& bytes) {
  return ErrorOf([&] { CheckStoredZip(bytes, "m.pt", "test model"); });
}

// One entry "hi" holding "123456789" (CRC-32 0xCBF43926), no data descriptor,
// no ZIP64 records: local header (41 bytes with name and data), central
// directory at 41 (48 bytes), end record at 89 (22 bytes).
const unsigned char kGolden[] = {
    // local header: signature, version 1.0, flags 0, method 0, time 0, date 1980-01-01
    0x50, 0x4b, 0x03, 0x04, 0x0a, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x21, 0x00,
    // CRC-32, compressed size 9, size 9, name length 2, extra length 0
    0x26, 0x39, 0xf4, 0xcb, 0x09, 0x00, 0x00, 0x00, 0x09, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00,
    'h', 'i', '1', '2', '3', '4', '5', '6', '7', '8', '9',
    // central directory: signature, made by 3.0 Unix, version 1.0, flags, method, time, date
    0x50, 0x4b, 0x01, 0x02, 0x14, 0x03, 0x0a, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x21, 0x00,
    // CRC-32, sizes, name length 2, extra 0, comment 0, disk 0, internal attributes
    0x26, 0x39, 0xf4, 0xcb, 0x09, 0x00, 0x00, 0x00, 0x09, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    // external attributes (-rw-r--r--), local header offset 0, name
    0x00, 0x00, 0xa4, 0x81, 0x00, 0x00, 0x00, 0x00, 'h', 'i',
    // end of central directory: signature, disks 0/0, entries 1/1, size 48, offset 41, comment 0
    0x50, 0x4b, 0x05, 0x06, 0x00, 0x00, 0x00, 0x00, 0x01, 0x00, 0x01, 0x00, 0x30, 0x00, 0x00, 0x00,
    0x29, 0x00, 0x00, 0x00, 0x00, 0x00};

std::string Golden() { return {reinterpret_cast<const char*>(kGolden), sizeof(kGolden)}; }

void Put16(std::string* b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 2; ++i) (*b)[at + i] = static_cast<char>((v >> (8 * i)) & 0xFF);
}
void Put32(std::string* b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) (*b)[at + i] = static_cast<char>((v >> (8 * i)) & 0xFF);
}
void Add16(std::string* b, std::uint32_t v) { b->append(2, '\0'), Put16(b, b->size() - 2, v); }
void Add32(std::string* b, std::uint32_t v) { b->append(4, '\0'), Put32(b, b->size() - 4, v); }
void Add64(std::string* b, std::uint64_t v) {
  Add32(b, static_cast<std::uint32_t>(v));
  Add32(b, static_cast<std::uint32_t>(v >> 32));
}

// How BuildZip lays an archive out.
struct ZipStyle {
  bool descriptor = true;  ///< flag bit 3: zeros in the local header, a descriptor after the data
  bool zip64 = true;       ///< ZIP64 end record and locator before the classic end record
  bool saturate = false;   ///< classic end fields and entry sizes/offsets 0xFF.., ZIP64 extras
  int align = 64;          ///< data offsets a multiple of this (0: no padding extra field)
  std::uint16_t method = 0;
};

struct ZipEntry {
  std::string name;
  std::string data;      ///< the content (its CRC-32 and size are recorded)
  std::string deflated;  ///< when not empty: the entry is deflated (method 8) to these bytes
};

// An archive and where its records are; ignored[i] is true for a byte the
// check does not look at (so that changing it is harmless).
struct Zip {
  std::string bytes;
  std::vector<bool> ignored;
  std::vector<std::size_t> local, central;
  std::size_t end = 0;
};

void Ignore(Zip* z, std::size_t from, std::size_t to) {
  z->ignored.resize(z->bytes.size(), false);
  for (std::size_t i = from; i < to; ++i) z->ignored[i] = true;
}

std::uint16_t MethodOf(const ZipEntry& e, const ZipStyle& s) {
  return e.deflated.empty() ? s.method : 8;
}
// The bytes after the local header.
const std::string& PayloadOf(const ZipEntry& e) { return e.deflated.empty() ? e.data : e.deflated; }

// A local header (and padding) as BuildZip writes it at offset `at`.
std::string LocalHeader(const ZipEntry& e, const ZipStyle& s, std::size_t at) {
  std::string h;
  const std::uint16_t flags = s.descriptor ? 0x0808 : 0x0800;
  Add32(&h, 0x04034b50);
  Add16(&h, 20), Add16(&h, flags), Add16(&h, MethodOf(e, s)), Add16(&h, 0), Add16(&h, 0x21);
  Add32(&h, s.descriptor ? 0 : Crc32(e.data));
  Add32(&h, s.descriptor ? 0 : static_cast<std::uint32_t>(PayloadOf(e).size()));
  Add32(&h, s.descriptor ? 0 : static_cast<std::uint32_t>(e.data.size()));
  std::size_t extra = 0;
  if (s.align > 0) {  // PyTorch's "FB" padding field: at least its 4-byte header
    const std::size_t start = at + 30 + e.name.size() + 4;
    extra = 4 + (s.align - start % s.align) % s.align;
  }
  Add16(&h, static_cast<std::uint32_t>(e.name.size())),
      Add16(&h, static_cast<std::uint32_t>(extra));
  h += e.name;
  if (extra > 0) {
    h += "FB";
    Add16(&h, static_cast<std::uint32_t>(extra - 4));
    h.append(extra - 4, 'Z');
  }
  return h;
}

Zip BuildZip(const std::vector<ZipEntry>& entries, const ZipStyle& s = {}) {
  Zip z;
  std::string& b = z.bytes;
  for (const ZipEntry& e : entries) {
    const std::size_t at = b.size();
    z.local.push_back(at);
    b += LocalHeader(e, s, at);
    Ignore(&z, at + 4, at + 6);                     // version needed
    Ignore(&z, at + 10, at + 14);                   // time, date
    Ignore(&z, at + 30 + e.name.size(), b.size());  // the padding extra field's content
    b += PayloadOf(e);
    if (s.descriptor) {
      const std::size_t d = b.size();
      Add32(&b, 0x08074b50), Add32(&b, Crc32(e.data));
      Add32(&b, static_cast<std::uint32_t>(PayloadOf(e).size()));
      Add32(&b, static_cast<std::uint32_t>(e.data.size()));
      Ignore(&z, d, b.size());
    }
  }
  const std::size_t cd = b.size();
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const ZipEntry& e = entries[i];
    const std::size_t at = b.size();
    z.central.push_back(at);
    const auto size = static_cast<std::uint32_t>(e.data.size());
    const auto compressed = static_cast<std::uint32_t>(PayloadOf(e).size());
    Add32(&b, 0x02014b50);
    Add16(&b, 0x031e), Add16(&b, 20), Add16(&b, s.descriptor ? 0x0808 : 0x0800);
    Add16(&b, MethodOf(e, s)), Add16(&b, 0), Add16(&b, 0x21);
    Add32(&b, Crc32(e.data));
    Add32(&b, s.saturate ? 0xFFFFFFFF : compressed), Add32(&b, s.saturate ? 0xFFFFFFFF : size);
    Add16(&b, static_cast<std::uint32_t>(e.name.size())), Add16(&b, s.saturate ? 28 : 0);
    Add16(&b, 0), Add16(&b, 0), Add16(&b, 0), Add32(&b, 0);
    Add32(&b, s.saturate ? 0xFFFFFFFF : static_cast<std::uint32_t>(z.local[i]));
    b += e.name;
    if (s.saturate) {  // ZIP64 extended information: size, compressed size, offset
      Add16(&b, 0x0001), Add16(&b, 24), Add64(&b, size), Add64(&b, compressed);
      Add64(&b, z.local[i]);
    }
    Ignore(&z, at + 4, at + 8);    // made by, version needed
    Ignore(&z, at + 12, at + 16);  // time, date
    Ignore(&z, at + 36, at + 42);  // attributes
  }
  const std::size_t cd_size = b.size() - cd;
  const std::size_t n = entries.size();
  if (s.zip64) {
    const std::size_t record = b.size();
    Add32(&b, 0x06064b50), Add64(&b, 44), Add16(&b, 0x031e), Add16(&b, 45);
    Add32(&b, 0), Add32(&b, 0), Add64(&b, n), Add64(&b, n), Add64(&b, cd_size), Add64(&b, cd);
    Ignore(&z, record + 12, record + 16);
    Add32(&b, 0x07064b50), Add32(&b, 0), Add64(&b, record), Add32(&b, 1);
  }
  z.end = b.size();
  Add32(&b, 0x06054b50), Add16(&b, 0), Add16(&b, 0);
  Add16(&b, s.saturate ? 0xFFFF : static_cast<std::uint32_t>(n));
  Add16(&b, s.saturate ? 0xFFFF : static_cast<std::uint32_t>(n));
  Add32(&b, s.saturate ? 0xFFFFFFFF : static_cast<std::uint32_t>(cd_size));
  Add32(&b, s.saturate ? 0xFFFFFFFF : static_cast<std::uint32_t>(cd));
  Add16(&b, 0);
  z.ignored.resize(b.size(), false);
  return z;
}

std::vector<ZipEntry> ThreeEntries() {
  // No size is a power of two: a flip of a zero local size (flag bit 3)
  // could make it the right one.
  return {{"archive/data.pkl", "\x80\x02}q."},
          {"archive/data/0", std::string(40, '\x01') + "tensor bytes"},
          {"archive/version", "10\n"}};
}

// Every single-bit flip is refused unless it is in a byte the check ignores,
// and those are accepted.
void ExpectEveryFlipRefusedButIgnoredBytes(const Zip& z) {
  ASSERT_EQ(Check(z.bytes), "");
  int refused = 0, ignored = 0;
  for (std::size_t i = 0; i < z.bytes.size(); ++i)
    for (int bit = 0; bit < 8; ++bit) {
      std::string m = z.bytes;
      m[i] = static_cast<char>(m[i] ^ (1 << bit));
      const std::string error = Check(m);
      if (z.ignored[i]) {
        EXPECT_EQ(error, "") << "byte " << i << " bit " << bit;
        ++ignored;
      } else {
        EXPECT_THAT(error, StartsWith("m.pt: not a test model (damaged: "))
            << "byte " << i << " bit " << bit;
        EXPECT_EQ(error.find('\n'), std::string::npos) << error;
        ++refused;
      }
    }
  EXPECT_GT(refused, 0);
}

TEST(Crc32Test, KnownValues) {
  EXPECT_EQ(Crc32("123456789"), 0xCBF43926u);  // the CRC-32/ISO-HDLC check value
  EXPECT_EQ(Crc32(""), 0x00000000u);
  EXPECT_EQ(Crc32("a"), 0xE8B7BE43u);
  EXPECT_EQ(Crc32("hello"), 0x3610A686u);
  EXPECT_EQ(Crc32(std::string(1, '\0')), 0xD202EF8Du);
}

TEST(CheckStoredZipTest, AcceptsTheGoldenArchive) {
  EXPECT_EQ(Check(Golden()), "");
  // Built by BuildZip in the same style (and without the UTF-8 flag), it is
  // the same bytes but for the version fields, the date and the attributes
  // (which the check ignores).
  ZipStyle plain;
  plain.descriptor = plain.zip64 = false;
  plain.align = 0;
  Zip z = BuildZip({{"hi", "123456789"}}, plain);
  Put16(&z.bytes, 6, 0), Put16(&z.bytes, z.central[0] + 8, 0);  // flags: no UTF-8 bit
  EXPECT_EQ(Check(z.bytes), "");
  ASSERT_EQ(z.bytes.size(), sizeof(kGolden));
  for (std::size_t i = 0; i < z.bytes.size(); ++i)
    if (!z.ignored[i]) {
      EXPECT_EQ(z.bytes[i], Golden()[i]) << "byte " << i;
    }
}

TEST(CheckStoredZipTest, NamesTheDamagedEntryInOneLine) {
  std::string b = Golden();
  b[36] = '0';  // "123456789" -> "123406789"
  EXPECT_EQ(Check(b), "m.pt: not a test model (damaged: entry \"hi\" fails its CRC-32 check)");
}

TEST(CheckStoredZipTest, RefusesEveryTruncation) {
  const std::string g = Golden();
  for (std::size_t n = 0; n < g.size(); ++n)
    EXPECT_THAT(Check(g.substr(0, n)), StartsWith("m.pt: not a test model (damaged: ")) << n;
  EXPECT_THAT(Check(""), HasSubstr("no zip end-of-central-directory record in its 0 bytes"));
  const std::string z = BuildZip(ThreeEntries()).bytes;
  for (std::size_t n = 0; n < z.size(); ++n)
    EXPECT_THAT(Check(z.substr(0, n)), StartsWith("m.pt: not a test model (damaged: ")) << n;
}

TEST(CheckStoredZipTest, RefusesBytesAddedOrRemoved) {
  const std::string z = BuildZip(ThreeEntries()).bytes;
  for (std::size_t at = 0; at <= z.size(); ++at) {
    EXPECT_NE(Check(z.substr(0, at) + "x" + z.substr(at)), "") << "inserted at " << at;
    if (at < z.size()) {
      EXPECT_NE(Check(z.substr(0, at) + z.substr(at + 1)), "") << "removed " << at;
    }
  }
  EXPECT_THAT(Check("junk" + z), HasSubstr("(damaged: "));  // every offset is 4 bytes off
}

TEST(CheckStoredZipTest, RefusesEveryBitFlipThatMatters) {
  ExpectEveryFlipRefusedButIgnoredBytes(BuildZip({{"hi", "123456789"}}, {false, false, false, 0}));
  ExpectEveryFlipRefusedButIgnoredBytes(BuildZip(ThreeEntries()));  // PyTorch's layout
  ExpectEveryFlipRefusedButIgnoredBytes(BuildZip(ThreeEntries(), {false, true, false, 0}));
  ExpectEveryFlipRefusedButIgnoredBytes(BuildZip(ThreeEntries(), {true, true, true, 64}));
}

TEST(CheckStoredZipTest, AcceptsSaturatedFieldsWithZip64Values) {
  EXPECT_EQ(Check(BuildZip(ThreeEntries(), {true, true, true, 64}).bytes), "");
  // Saturated without a ZIP64 record: the classic values are taken as they
  // are, and they do not describe the archive.
  EXPECT_NE(Check(BuildZip(ThreeEntries(), {true, false, true, 64}).bytes), "");
}

TEST(CheckStoredZipTest, RefusesUnknownMethodsEncryptionAndSizeMismatches) {
  ZipStyle bzip2;
  bzip2.method = 12;
  EXPECT_THAT(Check(BuildZip(ThreeEntries(), bzip2).bytes),
              HasSubstr("(damaged: entry \"archive/data.pkl\" is compressed with method 12; "
                        "PyTorch stores (0) or deflates (8) its entries)"));
  Zip z = BuildZip(ThreeEntries());
  Put32(&z.bytes, z.central[1] + 20, 12);  // compressed size != size
  EXPECT_THAT(Check(z.bytes), HasSubstr("entry \"archive/data/0\" is stored but its compressed "
                                        "size 12 differs from its size 52"));
  z = BuildZip(ThreeEntries());
  Put16(&z.bytes, z.central[2] + 8, 0x0809), Put16(&z.bytes, z.local[2] + 6, 0x0809);
  EXPECT_THAT(Check(z.bytes), HasSubstr("entry \"archive/version\" is encrypted or patched"));
}

// Raw deflate streams (RFC 1951). kDeflatedA is worked out by hand: 0x4b =
// BFINAL 1, BTYPE 01 (fixed codes), then 'a' (fixed code 0x30 + 0x61 = 0x91,
// 8 bits MSB first) and end-of-block (256: 7 zero bits), 6 padding bits.
// The others are python3's zlib (wbits -15): a fixed-code block with
// back-references, a stored block, a dynamic-code block of TorchScript-like
// code, and that code in two blocks around a full flush (an empty stored
// block).
const std::string kDeflatedA("\x4b\x04\x00", 3);
const std::string kHello = "hello hello hello hello\n";
const std::string kHelloFixed("\xcb\x48\xcd\xc9\xc9\x57\xc8\x40\x27\xb9\x00", 11);
const std::string kHelloStored =
    std::string("\x01\x18\x00\xe7\xff", 5) + "hello hello hello hello\n";
const std::string kCode = R"(class Linear(Module):
  __parameters__ = ["weight", "bias", ]
  __buffers__ = []
  weight : Tensor
  bias : Tensor
  training : bool
  _is_full_backward_hook : Optional[bool]
  def forward(self: __torch__.torch.nn.modules.linear.Linear,
    input: Tensor) -> Tensor:
    weight = self.weight
    bias = self.bias
    return torch.linear(input, weight, bias)
)";
const std::string kCodeDynamic(
    "\x4d\x4f\x31\x6e\xc3\x30\x0c\xdc\xf3\x0a\xc2\x93\x0d\xb8\x7a\x80\x81\xf4\x05\x2d\xba\x74\x0b"
    "\x02\x42\xb6\xa5\x58\x88\x42\x19\x94\x84\x7c\xbf\x12\xe5\x06\x99\x48\x1e\x8f\xc7\xbb\xc5\xeb"
    "\x18\xe1\xcb\x91\xd1\xdc\x7f\x87\x35\x7b\x33\x4c\x27\x00\xc4\x5d\xb3\x7e\x98\x64\x38\x22\xc2"
    "\x19\x2e\xdd\xd3\xb8\xdb\x96\xba\x11\xba\xd9\xe9\x58\xea\x55\x78\x73\xb6\xf6\x45\xaa\x50\xe3"
    "\xc1\x04\xbf\x86\x62\xe0\x82\x54\xfe\xfb\x9c\x58\x3b\x72\x74\x2b\xd8\x1c\x82\xaf\x32\x2e\xa2"
    "\xcd\xde\xe3\xac\x97\xfb\x53\xf3\x8a\x5b\x08\xf7\xb2\xff\xd9\x93\x0b\xa4\xfd\xa5\x12\xab\xfa"
    "\x6a\x2c\xd8\xc0\x95\xd3\x47\xe3\xed\x54\x2c\xa4\xc0\xcb\x86\xa8\xa4\x2a\x22\xf5\x90\x20\x51"
    "\x79\xc9\xa5\x5a\xbc\xb1\x5c\x03\x38\xda\x73\xfa\xf7\x32\xc0\xc7\xe7\xd1\x4e\xb2\x3d\xbc\x9f"
    "\xa1\x4a\xab\x36\xc9\x42\x22\x1c\x70\xed\x05\x64\x93\x32\x13\xb4\xb7\xed\x57\x2f\xfa\xe3\x21"
    "\x34\xca\xdd\x70\xfa\x03",
    213);
const std::string kCodeTwoBlocks(
    "\x4a\xce\x49\x2c\x2e\x56\xf0\xc9\xcc\x4b\x4d\x2c\xd2\xf0\xcd\x4f\x29\xcd\x49\xd5\xb4\xe2\x52"
    "\x50\x88\x8f\x2f\x48\x2c\x4a\xcc\x4d\x2d\x49\x2d\x2a\x8e\x8f\x57\xb0\x55\x88\x56\x2a\x4f\xcd"
    "\x4c\xcf\x28\x51\xd2\x51\x50\x4a\xca\x4c\x2c\x06\xd2\xb1\x60\x75\x49\xa5\x69\x69\x70\x45\x20"
    "\x21\x88\x3a\x05\x2b\x85\x90\xd4\xbc\xe2\xfc\x22\x2e\x05\x00\x00\x00\x00\xff\xff\x35\x4f\x49"
    "\x0e\x83\x30\x0c\xbc\xf3\x0a\x1f\x41\xa2\x79\x00\x52\xfb\x82\x4a\xbd\xf4\x56\x55\x56\x80\x04"
    "\x22\x52\xbb\xca\x22\xbe\xdf\xc4\xd0\x93\xed\x99\xf1\x8c\x0d\xa3\xd3\x11\x06\x78\x1a\x8a\x1c"
    "\x1a\x80\x14\xb4\x23\x47\x4b\xc1\x46\x66\x5f\x10\x74\x11\x6d\xf6\x1e\x47\x3d\x6d\xbb\x0e\x33"
    "\xae\xcc\x5b\xe1\x1f\xdf\xe4\x98\xb4\x7f\x55\xe1\xbb\x28\x67\x63\xc1\x72\xa8\x9a\x36\x1a\x6f"
    "\x07\x40\x4c\x1c\xa6\x15\x51\x49\x55\x44\xea\xc3\x73\xf6\x26\x2a\xef\xc8\xe8\xa0\xee\x52\xfa"
    "\xb2\x0d\xe0\xe8\x9b\xd3\xff\x96\x0e\x2e\xb7\xb3\x1d\x84\xdd\x8d\x5b\xd6\x04\x57\xa8\xd6\xea"
    "\x98\x84\x90\x17\x4e\xb8\xf6\x02\x06\x93\x72\x20\x38\x62\x8f\xac\x56\xfc\xfb\xd3\xa8\x97\xbd"
    "\xae\xf9\x01",
    256);

std::vector<ZipEntry> DeflatedEntries() {
  return {{"archive/a", "a", kDeflatedA},
          {"archive/hello_fixed", kHello, kHelloFixed},
          {"archive/hello_stored", kHello, kHelloStored},
          {"archive/code/dynamic.py", kCode, kCodeDynamic},
          {"archive/code/two_blocks.py", kCode, kCodeTwoBlocks},
          {"archive/data/0", std::string(64, '\x02')}};
}

TEST(CheckStoredZipTest, AcceptsDeflatedEntriesAndChecksWhatTheyInflateTo) {
  ASSERT_EQ(kCode.size(), 358u);
  EXPECT_EQ(Crc32(kCode), 0x9DB4FB71u);
  EXPECT_EQ(Check(BuildZip(DeflatedEntries()).bytes), "");
  EXPECT_EQ(Check(BuildZip(DeflatedEntries(), {false, false, false, 0}).bytes), "");
  // Each stream with the wrong content, size or a trailing byte.
  EXPECT_THAT(Check(BuildZip({{"x", "b", kDeflatedA}}).bytes),
              HasSubstr("(damaged: entry \"x\" fails its CRC-32 check)"));
  EXPECT_THAT(Check(BuildZip({{"x", kHello + "!", kHelloFixed}}).bytes),
              HasSubstr("entry \"x\" inflates to 24 bytes, its recorded size is 25"));
  EXPECT_THAT(Check(BuildZip({{"x", "hello", kHelloFixed}}).bytes),
              HasSubstr("entry \"x\" does not inflate: it inflates to more than its recorded 5 "
                        "bytes"));
  EXPECT_THAT(
      Check(BuildZip({{"x", kHello, kHelloFixed + std::string(1, '\0')}}).bytes),
      HasSubstr("does not inflate: the deflate stream ends 1 bytes before the entry's end"));
  EXPECT_THAT(Check(BuildZip({{"x", kHello, kHelloFixed.substr(0, 10)}}).bytes),
              HasSubstr("does not inflate: the deflate stream is cut short"));
  EXPECT_THAT(Check(BuildZip({{"x", kHello, "\x07"}}).bytes),
              HasSubstr("does not inflate: a deflate block of the reserved type 3"));
  std::string bad_length = kHelloStored;
  bad_length[3] ^= 1;
  EXPECT_THAT(Check(BuildZip({{"x", kHello, bad_length}}).bytes),
              HasSubstr("a stored deflate block's length check fails"));
  // A size beyond any deflate ratio is refused before inflating.
  EXPECT_THAT(
      Check(BuildZip({{"x", std::string(5000, 'a'), kDeflatedA}}).bytes),
      HasSubstr("entry \"x\" claims to inflate 3 bytes to 5000, beyond any deflate stream"));
  // Stored data called deflated.
  Zip z = BuildZip(ThreeEntries());
  Put16(&z.bytes, z.central[0] + 10, 8), Put16(&z.bytes, z.local[0] + 8, 8);
  EXPECT_THAT(Check(z.bytes), HasSubstr("entry \"archive/data.pkl\" does not inflate: "));
}

TEST(CheckStoredZipTest, RefusesEveryBitFlipInDeflatedDataThatChangesIt) {
  // The flips (byte * 8 + bit) after which zlib inflates each stream to the
  // same bytes (python3: zlib.decompressobj(-15) on every mutant): padding
  // bits after the last block and after a stored block's header, and in the
  // code a few extra bits of back-references that copy equal text.
  const std::vector<std::pair<std::string, std::set<int>>> streams = {
      {kDeflatedA, {2 * 8 + 2, 2 * 8 + 3, 2 * 8 + 4, 2 * 8 + 5, 2 * 8 + 6, 2 * 8 + 7}},
      {kHelloFixed, {}},
      {kHelloStored, {3, 4, 5, 6, 7}},
      {kCodeDynamic,
       {174 * 8 + 2, 212 * 8 + 3, 212 * 8 + 4, 212 * 8 + 5, 212 * 8 + 6, 212 * 8 + 7}},
      {kCodeTwoBlocks,
       {84 * 8 + 1, 84 * 8 + 2, 84 * 8 + 3, 84 * 8 + 4, 84 * 8 + 5, 84 * 8 + 6, 84 * 8 + 7,
        214 * 8 + 5, 255 * 8 + 2, 255 * 8 + 3, 255 * 8 + 4, 255 * 8 + 5, 255 * 8 + 6,
        255 * 8 + 7}}};
  for (const auto& [deflated, harmless] : streams) {
    const ZipEntry* entry = nullptr;
    const std::vector<ZipEntry> all = DeflatedEntries();
    for (const ZipEntry& e : all)
      if (e.deflated == deflated) entry = &e;
    ASSERT_NE(entry, nullptr);
    const Zip z = BuildZip({*entry});
    const std::size_t begin = z.local[0] + 64;  // the data, aligned to 64
    ASSERT_EQ(z.bytes.substr(begin, deflated.size()), deflated);
    std::set<int> accepted;
    for (std::size_t i = 0; i < deflated.size(); ++i)
      for (int bit = 0; bit < 8; ++bit) {
        std::string m = z.bytes;
        m[begin + i] = static_cast<char>(m[begin + i] ^ (1 << bit));
        const std::string error = Check(m);
        if (error.empty())
          accepted.insert(static_cast<int>(i) * 8 + bit);
        else
          EXPECT_THAT(error, StartsWith("m.pt: not a test model (damaged: entry \"" + entry->name));
      }
    EXPECT_EQ(accepted, harmless) << entry->name;
  }
}

TEST(CheckStoredZipTest, RefusesEntriesPointingOutside) {
  Zip z = BuildZip(ThreeEntries());
  Put32(&z.bytes, z.central[2] + 42, 0x7FFFFFF0);
  EXPECT_THAT(Check(z.bytes),
              HasSubstr("entry \"archive/version\": its local header at offset 2147483632 is not "
                        "before the central directory"));
  z = BuildZip(ThreeEntries());
  Put32(&z.bytes, z.central[2] + 42, static_cast<std::uint32_t>(z.central[0]));
  EXPECT_THAT(Check(z.bytes), HasSubstr("its local header at offset"));
  z = BuildZip(ThreeEntries());
  Put32(&z.bytes, z.central[2] + 42, static_cast<std::uint32_t>(z.local[1]));
  EXPECT_THAT(Check(z.bytes),
              HasSubstr("entry \"archive/version\": its local header names \"archive/data/0\""));
  // Sizes (with their CRC-32) running past the central directory.
  z = BuildZip(ThreeEntries());
  Put32(&z.bytes, z.central[2] + 20, 100000), Put32(&z.bytes, z.central[2] + 24, 100000);
  EXPECT_THAT(Check(z.bytes), HasSubstr("its 100000 bytes at offset"));
  // The central directory outside the file, or with an entry count that does not fill it.
  z = BuildZip(ThreeEntries(), {true, false, false, 64});
  Put32(&z.bytes, z.end + 16, 0xFFFFFF00);
  EXPECT_THAT(Check(z.bytes), HasSubstr("the central directory (offset 4294967040"));
  z = BuildZip(ThreeEntries(), {true, false, false, 64});
  Put16(&z.bytes, z.end + 8, 2), Put16(&z.bytes, z.end + 10, 2);
  EXPECT_THAT(Check(z.bytes),
              HasSubstr("the central directory holds 61 bytes after its 2 entries"));
  z = BuildZip(ThreeEntries(), {true, false, false, 64});
  Put16(&z.bytes, z.end + 8, 60000), Put16(&z.bytes, z.end + 10, 60000);
  EXPECT_THAT(Check(z.bytes), HasSubstr("60000 entries do not fit"));
  z = BuildZip(ThreeEntries());
  Put16(&z.bytes, z.end + 10, 4);
  EXPECT_THAT(Check(z.bytes), HasSubstr("entries: 4 in the end-of-central-directory record, 3 in "
                                        "the ZIP64 one"));
}

TEST(CheckStoredZipTest, RefusesOverlapsDuplicatesAndEmptyArchives) {
  // "b"'s local header hidden inside "a"'s data, its central entry pointing there.
  ZipStyle s;
  s.align = 0;
  const ZipEntry b{"b", "xyz"};
  const std::string inner = LocalHeader(b, s, 0) + b.data;
  Zip z = BuildZip({{"a", inner + "tail"}, b}, s);
  Put32(&z.bytes, z.central[1] + 42, static_cast<std::uint32_t>(z.local[0] + 30 + 1));
  EXPECT_THAT(Check(z.bytes), HasSubstr("entry \"b\" overlaps entry \"a\""));
  EXPECT_THAT(Check(BuildZip({{"a", "1"}, {"a", "2"}}).bytes),
              HasSubstr("two entries are named \"a\""));
  EXPECT_THAT(Check(BuildZip({}).bytes), HasSubstr("the archive has no entries"));
}

TEST(CheckStoredZipTest, QuotesNamesFromTheFileOnOneLine) {
  Zip z = BuildZip({{"bad\n\"name\"\\", "data"}});
  z.bytes[z.local[0] + 64] ^= 1;  // the data (aligned to 64)
  EXPECT_THAT(Check(z.bytes), HasSubstr("entry \"bad\\x0a\\x22name\\x22\\x5c\" fails its CRC-32"));
  z = BuildZip({{std::string(200, 'n'), "data"}});
  z.bytes[z.local[0] + 256] ^= 1;
  EXPECT_THAT(Check(z.bytes), HasSubstr("entry \"" + std::string(80, 'n') + "\"... fails"));
}

TEST(CheckStoredZipTest, AcceptsTheCommittedTinyCheckpointAndRefusesItsDamage) {
  const std::string path =
      std::string(HINDSIGHT_SOURCE_DIR) + "/src/core/test/data/tiny_checkpoint.pt";
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in) << path;
  const std::string file{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  ASSERT_EQ(Check(file), "");
  for (std::size_t n = 0; n < file.size(); n += 1009)
    EXPECT_THAT(Check(file.substr(0, n)), StartsWith("m.pt: not a test model (damaged: ")) << n;
  // A flip every 101 bytes: about a sixth of the file is bytes the check
  // ignores (the padding before each 64-byte aligned tensor, the data
  // descriptors, versions, times and attributes).
  int refused = 0, accepted = 0;
  for (std::size_t i = 0; i < file.size(); i += 101) {
    std::string m = file;
    m[i] ^= 0x10;
    (Check(m).empty() ? accepted : refused) += 1;
  }
  EXPECT_GT(refused, 4 * accepted) << refused << " refused, " << accepted << " accepted";
}

}  // namespace
}  // namespace hindsight
