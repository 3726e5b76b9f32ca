#pragma once
/// \file hash.h
/// FNV-1a 64-bit hashing (Fowler/Noll/Vo, the "1a" variant: xor the byte, then multiply by the
/// 64-bit FNV prime). Used for the content hash of a batch case (canonical JSON of everything
/// that defines it) and for the bytes of the model files it reads. Not cryptographic: it detects
/// changed inputs, it does not resist forgery.

#include <cstdint>
#include <string>
#include <string_view>

namespace rfeps::batch {

/// FNV-1a 64 offset basis (the hash of the empty string).
inline constexpr std::uint64_t kFnv1a64Basis = 0xcbf29ce484222325ULL;

/// Continues an FNV-1a 64 hash `h` over `bytes` (start with kFnv1a64Basis).
std::uint64_t fnv1a64_update(std::uint64_t h, std::string_view bytes);

/// FNV-1a 64 of `bytes`.
std::uint64_t fnv1a64(std::string_view bytes);

/// FNV-1a 64 of the bytes of the file `path`, read in chunks.
/// Throws IoError naming the file when it cannot be opened or read.
std::uint64_t fnv1a64_file(const std::string& path);

/// 16 lower-case hex digits, most significant first (e.g. "cbf29ce484222325").
std::string to_hex(std::uint64_t h);

}  // namespace rfeps::batch
