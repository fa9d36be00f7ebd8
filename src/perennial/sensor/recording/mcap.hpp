#pragma once
// MCAP files (https://mcap.dev/spec): read after the public specification (chunks uncompressed, lz4 or
// zstd; summary and message indexes used when present, the data section scanned when not) and written
// (ros2msg schemas, CDR messages, chunked with a summary) so Foxglove and ros2 bag open them.
#include <filesystem>
#include <memory>

#include "perennial/sensor/recording/message_log.hpp"

namespace perennial::sensor::recording {

enum class McapCompression { kNone, kLz4, kZstd };

std::unique_ptr<MessageLog> open_mcap(const std::filesystem::path& file);
/// Creates (replaces) `file`; messages are CDR serialized.
std::unique_ptr<MessageLogWriter> create_mcap(const std::filesystem::path& file,
                                              McapCompression compression = McapCompression::kZstd);

}  // namespace perennial::sensor::recording
