#pragma once

// Files that survive a power cut: written whole and fsync'd, their directory fsync'd after a
// change. Internal to storage (recovery files).

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

namespace hsc::storage::detail {

/// The system's text for an errno value.
std::string SystemError(int error);

/// fsyncs a directory, so that a file created, renamed or removed in it stays so.
/// @throws StorageError naming the directory and the system's reason.
void SyncDirectory(const std::filesystem::path& directory);

/// Writes all bytes to a new file (never an existing one) and fsyncs it; removes the file on any
/// failure.
/// @throws StorageError naming the file, the size and the system's reason.
void WriteNewFile(const std::filesystem::path& file, std::span<const std::uint8_t> bytes);

}  // namespace hsc::storage::detail
