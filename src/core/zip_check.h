// The container check in front of LibTorch's model reader (issue 14).
//
// Every model file hindsight loads (predictor checkpoints, `torchscript:`
// modules, VQ-VAE and CVAE checkpoints) is a ZIP archive written by PyTorch's
// serialiser (miniz): its tensors and pickles STORED (method 0, 64-byte
// aligned by a padding extra field), its TorchScript code (code/*.py) DEFLATED
// (method 8) where that is smaller, each entry with its CRC-32 and a data
// descriptor after its data, then the central directory, a ZIP64
// end-of-central-directory record and locator, and the classic
// end-of-central-directory record. LibTorch's zip and pickle readers are not
// hardened against damaged input (its miniz is built without its CRC-32
// checks, and LibTorch cannot be fuzzed or sanitised here), so the loaders
// hand the bytes to torch only after CheckStoredZip has verified the whole
// container and every entry's content.
//
// Torch-free and dependency-free (its own CRC-32 and inflate, no zlib), so
// that a libFuzzer target can call it directly.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace hindsight {

/// The CRC-32 of `bytes` as ZIP records it (CRC-32/ISO-HDLC: reflected
/// polynomial 0xEDB88320, initial value and final xor 0xFFFFFFFF), e.g.
/// Crc32("123456789") == 0xCBF43926.
std::uint32_t Crc32(std::string_view bytes);

/// Checks that `bytes` is an intact ZIP archive of stored or deflated entries,
/// as PyTorch writes model files, before any of it reaches torch:
///  - the end-of-central-directory record ends the file (its comment length
///    accounts for every byte after it), on disk 0 of 1;
///  - a ZIP64 locator just before it (optional) points to a ZIP64 record that
///    ends where the locator starts, and every field of the classic record
///    that is not saturated (0xFFFF / 0xFFFFFFFF) equals the ZIP64 one (the
///    reader uses the ZIP64 values);
///  - the central directory lies inside the file and ends exactly where the
///    end records start; its entry count matches on both count fields and
///    fills it exactly, at least one entry;
///  - every entry: in bounds (header, name, extra, comment), not encrypted or
///    patched (general-purpose bits 0, 5, 6, 13 clear), on disk 0, stored
///    (method 0, compressed size == size) or deflated (method 8, size at most
///    1032 times the compressed size); sizes and offset from its ZIP64 extra
///    field where saturated; its local header at its offset has the local
///    signature, the same flags, method and name, and the same CRC-32 and
///    sizes (or zeros, with flag bit 3: they follow the data); its data lies
///    inside the file before the central directory and does not overlap
///    another entry; no two entries share a name;
///  - every entry's content: a deflated one is a valid deflate stream (RFC
///    1951) that ends in its last byte and inflates to exactly its size; the
///    CRC-32 of the (inflated) content equals the recorded one.
/// Throws InvalidInput with one line, "<source>: not a <what> (damaged:
/// <reason>)", e.g. `m.pt: not a hindsight predictor checkpoint (damaged:
/// entry "archive/data/3" fails its CRC-32 check)` (entry names are quoted
/// with control and non-ASCII bytes escaped, at most 80 bytes shown).
///
/// What this guarantees: a truncated file, bytes inserted or removed, and a
/// bit flip or a zeroed range anywhere in the data or in a field the reader
/// uses are refused here (a random change defeats the CRC-32 with probability
/// 2^-32; CRC-32 catches every burst of up to 32 bits). Bytes the reader
/// ignores are not checked: timestamps, version fields, attributes, the
/// content of extra fields (the padding PyTorch aligns its data with), the
/// data descriptors after each entry's data and the padding bits of a deflate
/// stream; changing them is harmless (about a sixth of a small checkpoint's
/// bytes, most of it padding). What it does not guarantee: a deliberately
/// crafted archive with valid CRCs (a hostile pickle, absurd tensor sizes)
/// still reaches torch.
///
/// Never reads outside `bytes`; allocates one small record per entry (the
/// count bounded by the size of the central directory) and inflates through
/// a fixed 32 KiB window (the inflated content is never held whole), so the
/// work is bounded by 1032 times the file size.
void CheckStoredZip(std::string_view bytes, const std::string& source, const std::string& what);

}  // namespace hindsight
