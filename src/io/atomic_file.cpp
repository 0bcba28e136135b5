#include "voxmatch/io/atomic_file.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "voxmatch/core/error.hpp"

namespace voxmatch::io {
namespace {

std::filesystem::path uniqueSibling(const std::filesystem::path& target) {
  static std::atomic<unsigned> counter{0};
  const std::string suffix =
      ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter.fetch_add(1));
  return target.string() + suffix;
}

std::filesystem::path parentOf(const std::filesystem::path& path) {
  const auto parent = path.parent_path();
  return parent.empty() ? std::filesystem::path(".") : parent;
}

// Writes `content` to `path` (created or truncated) and flushes; on failure removes what was
// written and returns false.
bool writeBytes(const std::filesystem::path& path, std::string_view content) {
  bool written = false;
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    written = static_cast<bool>(out);
  }
  if (!written) {
    std::error_code ignored;
    std::filesystem::remove(path, ignored);
  }
  return written;
}

}  // namespace

void writeFileAtomically(const std::filesystem::path& file, std::string_view content) {
  const auto folder = parentOf(file);
  if (!std::filesystem::is_directory(folder)) {
    throw DataError(file, 0, "output folder does not exist", folder.string());
  }
  const auto temporary = uniqueSibling(file);
  if (!writeBytes(temporary, content)) throw DataError(file, 0, "cannot write file");
  std::error_code ec;
  std::filesystem::rename(temporary, file, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw DataError(file, 0, "cannot move file into place", ec.message());
  }
}

StagedFileStream::StagedFileStream(std::filesystem::path file) : file_(std::move(file)) {
  out_.open(file_, std::ios::binary | std::ios::trunc);
  if (!out_) throw DataError(file_, 0, "cannot create file");
}

StagedFileStream::~StagedFileStream() {
  if (closed_) return;
  out_.close();
  std::error_code ignored;
  std::filesystem::remove(file_, ignored);
}

void StagedFileStream::append(std::string_view content) {
  if (closed_) throw std::logic_error("StagedFileStream::append after close");
  out_.write(content.data(), static_cast<std::streamsize>(content.size()));
  if (!out_) throw DataError(file_, 0, "cannot write file");
}

void StagedFileStream::close() {
  if (closed_) return;
  out_.flush();
  const bool written = static_cast<bool>(out_);
  out_.close();
  if (!written || out_.fail()) throw DataError(file_, 0, "cannot write file");
  closed_ = true;
}

bool pathsOverlap(const std::filesystem::path& a, const std::filesystem::path& b) {
  const auto resolved = [](const std::filesystem::path& p) {
    std::filesystem::path r = std::filesystem::weakly_canonical(std::filesystem::absolute(p));
    if (r.filename().empty()) r = r.parent_path();  // "dir/" names dir
    return r;
  };
  const std::filesystem::path ra = resolved(a);
  const std::filesystem::path rb = resolved(b);
  const auto [ia, ib] = std::mismatch(ra.begin(), ra.end(), rb.begin(), rb.end());
  return ia == ra.end() || ib == rb.end();
}

void requireOutputApart(std::string_view out_option, const std::filesystem::path& out,
                        const std::vector<InputPath>& inputs) {
  for (const InputPath& input : inputs) {
    if (input.path.empty() || !std::filesystem::exists(input.path)) continue;
    if (pathsOverlap(out, input.path)) {
      throw OptionError(std::string(out_option),
                        "must not be, contain or lie inside " + std::string(input.what) + " " +
                            input.path.string() +
                            " (outputs never replace inputs, --force included)",
                        out.string());
    }
  }
}

void writeStagedFile(const std::filesystem::path& file, std::string_view content) {
  if (!writeBytes(file, content)) throw DataError(file, 0, "cannot write file");
}

StagedFolder::StagedFolder(std::filesystem::path target, bool replace_existing)
    : target_(std::move(target)), replace_existing_(replace_existing) {
  if (std::filesystem::exists(target_) && !replace_existing_) {
    throw DataError(target_, 0, "output already exists (pass --force to replace it)");
  }
  const auto parent = parentOf(target_);
  std::error_code ec;
  std::filesystem::create_directories(parent, ec);
  if (ec) throw DataError(parent, 0, "cannot create folder", ec.message());
  staging_ = uniqueSibling(target_);
  std::filesystem::create_directory(staging_, ec);
  if (ec) throw DataError(staging_, 0, "cannot create folder", ec.message());
}

StagedFolder::~StagedFolder() {
  if (!committed_) {
    std::error_code ignored;
    std::filesystem::remove_all(staging_, ignored);
  }
}

void StagedFolder::commit() {
  std::error_code ec;
  std::filesystem::path backup;
  if (std::filesystem::exists(target_)) {
    if (!replace_existing_) {
      throw DataError(target_, 0, "output already exists (pass --force to replace it)");
    }
    // Move the old output aside first, so that a failed rename can put it back.
    backup = uniqueSibling(target_.string() + ".old");
    std::filesystem::rename(target_, backup, ec);
    if (ec) throw DataError(target_, 0, "cannot replace existing output", ec.message());
  }
  std::filesystem::rename(staging_, target_, ec);
  if (ec) {
    if (!backup.empty()) {
      std::error_code ignored;
      std::filesystem::rename(backup, target_, ignored);
    }
    throw DataError(target_, 0, "cannot move output into place", ec.message());
  }
  committed_ = true;
  if (!backup.empty()) std::filesystem::remove_all(backup, ec);
}

}  // namespace voxmatch::io
