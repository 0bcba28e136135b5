#include "voxmatch/dist/spool.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <system_error>

namespace voxmatch::dist {
namespace {

[[noreturn]] void fail(const std::string& what, const std::filesystem::path& folder, int error) {
  throw std::filesystem::filesystem_error(what, folder,
                                          std::error_code(error, std::generic_category()));
}

}  // namespace

Spool::Spool() : folder_(std::filesystem::temp_directory_path()) {
  std::string name = (folder_ / "voxmatch-spool-XXXXXX").string();
  const int fd = ::mkstemp(name.data());
  if (fd < 0) fail("cannot create a spool file", folder_, errno);
  ::unlink(name.c_str());
  file_ = ::fdopen(fd, "w+b");
  if (file_ == nullptr) {
    const int error = errno;
    ::close(fd);
    fail("cannot open the spool file", folder_, error);
  }
}

Spool::~Spool() {
  if (file_ != nullptr) std::fclose(file_);
}

void Spool::append(const std::string& record) {
  if (reading_) throw std::logic_error("Spool::append after next()");
  const std::uint64_t n = record.size();
  if (std::fwrite(&n, sizeof n, 1, file_) != 1 ||
      (n > 0 && std::fwrite(record.data(), 1, n, file_) != n)) {
    fail("cannot write the spool file", folder_, errno != 0 ? errno : EIO);
  }
  ++records_;
}

std::string Spool::next() {
  if (read_ == records_) throw std::out_of_range("Spool::next: every record was read");
  if (!reading_) {
    if (std::fflush(file_) != 0) fail("cannot write the spool file", folder_, errno);
    std::rewind(file_);
    reading_ = true;
  }
  std::uint64_t n = 0;
  if (std::fread(&n, sizeof n, 1, file_) != 1) {
    fail("cannot read the spool file back", folder_, errno != 0 ? errno : EIO);
  }
  std::string record(n, '\0');
  if (n > 0 && std::fread(record.data(), 1, n, file_) != n) {
    fail("cannot read the spool file back", folder_, errno != 0 ? errno : EIO);
  }
  ++read_;
  return record;
}

}  // namespace voxmatch::dist
